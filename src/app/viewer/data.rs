//! The viewer's data block: the run's geometry as JSON numbers and its frames as base64
//! typed arrays, thinned to a byte budget; infinite planes cut to finite polygons.
//!
//! Layout of the frames (all little-endian, `F` frames kept, `N` rods, frame-major):
//!
//! | field | type | count | meaning |
//! |---|---|---|---|
//! | `time` | f64 | F | frame time (s): the trajectory's sample times, and those of `geometry.json`'s `empty_samples` that bound a stretch without a rod |
//! | `position` | f32 | F × N × 3 | rod centre minus `origin` (m) |
//! | `quaternion` | i16 | F × N × 4 | `[x, y, z, w]` × 32767, rounded (the page renormalises); `[0, 0, 0, 0]`: the rod is absent from the frame |
//! | `speed` | f32 | F × N | speed of the centre (m/s) |
//!
//! A rod absent from a frame (not yet poured in, or gone through a sink) has zeros in all three
//! (a unit quaternion has a component of at least 1/2, so no rotation is encoded as zeros);
//! the page hides it there. Version 2 of the block; version 1 had every rod in every frame.
//! That is [`BYTES_PER_ROD_FRAME`] bytes per rod and frame plus 8 per frame. Positions are
//! stored relative to the centre of the rods' extent so that f32 keeps sub-micrometre
//! precision wherever the scene sits; quaternions to 1/32767 move a rod's tip by less than
//! 2e-5 of its length.

use super::geometry::{RodRecord, WallRecord};
use super::{ViewerError, ViewerInput};
use serde::Serialize;

/// Bytes per rod and frame: position 3 × f32, quaternion 4 × i16, speed f32.
pub const BYTES_PER_ROD_FRAME: usize = 12 + 8 + 4;
/// Bytes per frame besides the rods: the time, f64.
pub const BYTES_PER_FRAME: usize = 8;
/// The value of `format` in the data block.
pub const DATA_FORMAT: &str = "rapier-rods viewer data";

/// The data block and what was kept.
#[derive(Clone, Debug)]
pub struct EncodedData {
    /// The JSON text (not yet escaped for HTML).
    pub json: String,
    /// Frames of the trajectory.
    pub frames_total: usize,
    /// Frames kept.
    pub frames_kept: usize,
    /// Every how many frames one was kept (1: all; the last frame is always kept).
    pub kept_every: usize,
    /// Bytes of frame data before base64.
    pub frame_bytes: usize,
}

/// Axis-aligned box (m).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Extent {
    /// Lowest corner.
    pub min: [f64; 3],
    /// Highest corner.
    pub max: [f64; 3],
}

#[derive(Serialize)]
struct DataJson<'a> {
    format: &'static str,
    version: u32,
    title: &'a str,
    /// Every coordinate below is relative to this point (m).
    origin: [f64; 3],
    gravity: [f64; 3],
    /// The rods' reach over the run, relative to `origin`.
    extent: Extent,
    rods: &'a [RodRecord],
    walls: Vec<WallJson>,
    frames: FramesJson,
}

#[derive(Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
enum WallJson {
    Plane {
        material: String,
        normal: [f64; 3],
        /// The finite piece drawn, counter-clockwise seen from the normal's side.
        corners: Vec<[f64; 3]>,
    },
    Cuboid {
        material: String,
        center: [f64; 3],
        rotation: [f64; 4],
        half_extents: [f64; 3],
    },
    Mesh {
        material: String,
        /// x, y, z of each vertex in turn.
        vertices: Vec<f64>,
        /// Three vertex indices per triangle.
        triangles: Vec<u32>,
    },
}

#[derive(Serialize)]
struct FramesJson {
    count: usize,
    rods: usize,
    source_count: usize,
    kept_every: usize,
    /// Largest speed of any rod in the kept frames (m/s): the top of the speed colours.
    max_speed: f64,
    time: String,
    position: String,
    quaternion: String,
    speed: String,
}

/// The indices of the frames kept out of `total` so that their data fit in `max_bytes`:
/// all of them, or every k-th from the first, with the last always kept. `None` when not even
/// the first and the last fit.
pub fn frames_to_keep(total: usize, rods: usize, max_bytes: usize) -> Option<(Vec<usize>, usize)> {
    let per_frame = BYTES_PER_FRAME + rods * BYTES_PER_ROD_FRAME;
    let fit = max_bytes / per_frame;
    if total <= fit {
        return Some(((0..total).collect(), 1));
    }
    if fit < 2 {
        return None;
    }
    let kept = |every: usize| (total - 1).div_ceil(every) + 1;
    // The smallest step that fits; kept(every) <= fit once every >= (total - 1) / (fit - 1).
    let mut every = ((total - 1) / (fit - 1)).max(2);
    while kept(every) > fit {
        every += 1;
    }
    let mut indices: Vec<usize> = (0..total).step_by(every).collect();
    if indices.last() != Some(&(total - 1)) {
        indices.push(total - 1);
    }
    Some((indices, every))
}

/// The rods' reach over all frames (m): the box around every capsule present, each centre
/// ± (|a_k| L/2 + r) along axis k for a rod of axis a.
pub fn rods_extent(input: &ViewerInput) -> Extent {
    let mut e = Extent {
        min: [f64::INFINITY; 3],
        max: [f64::NEG_INFINITY; 3],
    };
    for frame in &input.frames {
        for (((p, q), rod), _) in frame
            .positions
            .iter()
            .zip(&frame.quaternions)
            .zip(&input.geometry.rods)
            .zip(&frame.present)
            .filter(|(_, present)| **present)
        {
            let axis = rotate_z(*q);
            for k in 0..3 {
                let reach = axis[k].abs() * 0.5 * rod.length + rod.radius;
                e.min[k] = e.min[k].min(p[k] - reach);
                e.max[k] = e.max[k].max(p[k] + reach);
            }
        }
    }
    if !e.min[0].is_finite() {
        // No rods: a unit box at the origin, so that planes still get a size.
        return Extent {
            min: [-0.5; 3],
            max: [0.5; 3],
        };
    }
    e
}

/// The piece of the plane through `point` with unit `normal` to draw: the rods' extent grown
/// by a margin, projected onto the plane, then cut by the other planes (`cutters`) to the
/// side the rods are on, so that a chute's floor ends at its side walls and the side walls
/// at its floor. If the cuts leave nothing, the uncut rectangle is drawn.
pub fn plane_polygon(
    point: [f64; 3],
    normal: [f64; 3],
    extent: &Extent,
    cutters: &[([f64; 3], [f64; 3])],
) -> Vec<[f64; 3]> {
    let size = (0..3)
        .map(|k| extent.max[k] - extent.min[k])
        .fold(0.0, f64::max);
    let margin = 0.15 * size;
    let (u, v) = plane_basis(normal);
    let (mut u0, mut u1, mut v0, mut v1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for corner in 0..8 {
        let c: [f64; 3] = std::array::from_fn(|k| {
            if corner >> k & 1 == 0 {
                extent.min[k] - margin
            } else {
                extent.max[k] + margin
            }
        });
        let d = sub(c, point);
        u0 = u0.min(dot(d, u));
        u1 = u1.max(dot(d, u));
        v0 = v0.min(dot(d, v));
        v1 = v1.max(dot(d, v));
    }
    let at =
        |a: f64, b: f64| -> [f64; 3] { std::array::from_fn(|k| point[k] + a * u[k] + b * v[k]) };
    let rectangle = vec![at(u0, v0), at(u1, v0), at(u1, v1), at(u0, v1)];
    let mut polygon = rectangle.clone();
    for (q, m) in cutters {
        polygon = clip(&polygon, *q, *m, 1e-9 * size.max(f64::MIN_POSITIVE));
    }
    if polygon.len() < 3 {
        rectangle
    } else {
        polygon
    }
}

/// Sutherland-Hodgman: the part of the convex polygon where `(x - q)·m >= -tolerance`.
fn clip(polygon: &[[f64; 3]], q: [f64; 3], m: [f64; 3], tolerance: f64) -> Vec<[f64; 3]> {
    let side = |p: [f64; 3]| dot(sub(p, q), m);
    let mut out = Vec::with_capacity(polygon.len() + 1);
    for (i, &a) in polygon.iter().enumerate() {
        let b = polygon[(i + 1) % polygon.len()];
        let (sa, sb) = (side(a), side(b));
        let (a_in, b_in) = (sa >= -tolerance, sb >= -tolerance);
        if a_in {
            out.push(a);
        }
        if a_in != b_in {
            // The crossing itself, on the plane; the tolerance only keeps corners already on
            // it from being doubled.
            let t = (sa / (sa - sb)).clamp(0.0, 1.0);
            out.push(std::array::from_fn(|k| a[k] + t * (b[k] - a[k])));
        }
    }
    out
}

/// Two unit vectors spanning the plane of `n`, with `u × v = n`.
fn plane_basis(n: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    // The world axis least aligned with n gives the best-conditioned cross product.
    let k = (0..3)
        .min_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs()))
        .unwrap_or(0);
    let mut a = [0.0; 3];
    a[k] = 1.0;
    let u = normalize(cross(n, a));
    (u, cross(n, u))
}

/// Builds the data block of `input` (checked by the caller) within `max_bytes` of frame data.
pub(crate) fn encode(input: &ViewerInput, max_bytes: usize) -> Result<EncodedData, ViewerError> {
    let rods = input.geometry.rods.len();
    let total = input.frames.len();
    let (kept, kept_every) =
        frames_to_keep(total, rods, max_bytes).ok_or(ViewerError::TooLarge {
            rods,
            bytes_per_frame: BYTES_PER_FRAME + rods * BYTES_PER_ROD_FRAME,
            limit: max_bytes,
        })?;
    let extent = rods_extent(input);
    let origin: [f64; 3] = std::array::from_fn(|k| 0.5 * (extent.min[k] + extent.max[k]));
    let relative = |p: [f64; 3]| -> [f64; 3] { sub(p, origin) };

    let mut time = Vec::with_capacity(kept.len() * 8);
    let mut position = Vec::with_capacity(kept.len() * rods * 12);
    let mut quaternion = Vec::with_capacity(kept.len() * rods * 8);
    let mut speed = Vec::with_capacity(kept.len() * rods * 4);
    let mut max_speed = 0.0f64;
    for &i in &kept {
        let f = &input.frames[i];
        time.extend_from_slice(&f.time.to_le_bytes());
        for r in 0..rods {
            // an absent rod: zeros throughout, whatever its entries hold
            let (shown, turn, v) = if f.present[r] {
                (relative(f.positions[r]), f.quaternions[r], f.speeds[r])
            } else {
                ([0.0; 3], [0.0; 4], 0.0)
            };
            for c in shown {
                position.extend_from_slice(&(c as f32).to_le_bytes());
            }
            for c in turn {
                let q = (c.clamp(-1.0, 1.0) * 32767.0).round() as i16;
                quaternion.extend_from_slice(&q.to_le_bytes());
            }
            speed.extend_from_slice(&(v as f32).to_le_bytes());
            max_speed = max_speed.max(v);
        }
    }
    let frame_bytes = time.len() + position.len() + quaternion.len() + speed.len();

    let planes: Vec<([f64; 3], [f64; 3])> = input
        .geometry
        .walls
        .iter()
        .filter_map(|w| match w {
            WallRecord::Plane { point, normal, .. } => Some((*point, *normal)),
            _ => None,
        })
        .collect();
    let mut plane_index = 0;
    let walls = input
        .geometry
        .walls
        .iter()
        .map(|w| match w {
            WallRecord::Plane {
                material,
                point,
                normal,
            } => {
                let others: Vec<_> = planes
                    .iter()
                    .enumerate()
                    .filter(|(j, _)| *j != plane_index)
                    .map(|(_, p)| *p)
                    .collect();
                plane_index += 1;
                WallJson::Plane {
                    material: material.clone(),
                    normal: *normal,
                    corners: plane_polygon(*point, *normal, &extent, &others)
                        .into_iter()
                        .map(relative)
                        .collect(),
                }
            }
            WallRecord::Cuboid {
                material,
                center,
                rotation,
                half_extents,
            } => WallJson::Cuboid {
                material: material.clone(),
                center: relative(*center),
                rotation: *rotation,
                half_extents: *half_extents,
            },
            WallRecord::Mesh {
                material,
                vertices,
                triangles,
            } => WallJson::Mesh {
                material: material.clone(),
                vertices: vertices.iter().flat_map(|v| relative(*v)).collect(),
                triangles: triangles.iter().flatten().copied().collect(),
            },
        })
        .collect();

    let data = DataJson {
        format: DATA_FORMAT,
        version: 2,
        title: &input.title,
        origin,
        gravity: input.geometry.gravity,
        extent: Extent {
            min: relative(extent.min),
            max: relative(extent.max),
        },
        rods: &input.geometry.rods,
        walls,
        frames: FramesJson {
            count: kept.len(),
            rods,
            source_count: total,
            kept_every,
            max_speed,
            time: base64(&time),
            position: base64(&position),
            quaternion: base64(&quaternion),
            speed: base64(&speed),
        },
    };
    // Every number is finite: the loader checked the files.
    let json = serde_json::to_string(&data).map_err(|e| ViewerError::Malformed {
        path: "the viewer's data".into(),
        message: e.to_string(),
    })?;
    Ok(EncodedData {
        json,
        frames_total: total,
        frames_kept: kept.len(),
        kept_every,
        frame_bytes,
    })
}

/// Standard base64 (RFC 4648, with padding), what the browser's `atob` reads.
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = u32::from(b[0]) << 16 | u32::from(b[1]) << 8 | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The unit quaternion `[x, y, z, w]` applied to the z axis: the rod's axis.
fn rotate_z([x, y, z, w]: [f64; 4]) -> [f64; 3] {
    [
        2.0 * (x * z + w * y),
        2.0 * (y * z - w * x),
        1.0 - 2.0 * (x * x + y * y),
    ]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|k| a[k] - b[k])
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn normalize(a: [f64; 3]) -> [f64; 3] {
    let n = dot(a, a).sqrt();
    a.map(|c| c / n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc4648_vectors() {
        for (plain, encoded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(plain.as_bytes()), encoded);
        }
        assert_eq!(base64(&[0xfb, 0xff]), "+/8=");
    }

    #[test]
    fn frames_are_thinned_to_the_budget_and_keep_the_last() {
        let per_frame = BYTES_PER_FRAME + 10 * BYTES_PER_ROD_FRAME;
        assert_eq!(
            frames_to_keep(5, 10, 5 * per_frame),
            Some(((0..5).collect(), 1))
        );
        for (total, fit) in [(6, 5), (100, 7), (101, 7), (1000, 2), (1000, 999), (3, 2)] {
            let (kept, every) = frames_to_keep(total, 10, fit * per_frame).unwrap();
            assert!(kept.len() <= fit, "{total} {fit}: {kept:?}");
            assert_eq!(kept[0], 0);
            assert_eq!(*kept.last().unwrap(), total - 1);
            assert!(every >= 2);
            // evenly spaced but for the last step
            for w in kept[..kept.len() - 1].windows(2) {
                assert_eq!(w[1] - w[0], every);
            }
            // the next smaller step would not fit
            let smaller = every - 1;
            if smaller >= 2 {
                assert!(
                    (total - 1).div_ceil(smaller) + 1 > fit,
                    "{total} {fit} {every}"
                );
            }
        }
        assert_eq!(frames_to_keep(10, 10, per_frame), None);
    }

    #[test]
    fn chute_floor_ends_at_its_side_walls_and_walls_at_the_floor() {
        let extent = Extent {
            min: [0.0, -0.1, 0.0],
            max: [0.4, 0.1, 0.004],
        };
        let floor = ([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]);
        let left = ([0.0, -0.15, 0.0], [0.0, 1.0, 0.0]);
        let right = ([0.0, 0.15, 0.0], [0.0, -1.0, 0.0]);
        let poly = plane_polygon(floor.0, floor.1, &extent, &[left, right]);
        let margin = 0.15 * 0.4;
        let ys: Vec<f64> = poly.iter().map(|p| p[1]).collect();
        let xs: Vec<f64> = poly.iter().map(|p| p[0]).collect();
        assert!(poly.iter().all(|p| p[2].abs() < 1e-15));
        assert!((ys.iter().fold(f64::MAX, |a, &b| a.min(b)) + 0.15).abs() < 1e-12);
        assert!((ys.iter().fold(f64::MIN, |a, &b| a.max(b)) - 0.15).abs() < 1e-12);
        assert!((xs.iter().fold(f64::MAX, |a, &b| a.min(b)) + margin).abs() < 1e-12);
        assert!((xs.iter().fold(f64::MIN, |a, &b| a.max(b)) - 0.4 - margin).abs() < 1e-12);
        // counter-clockwise seen from the normal: positive signed area about z
        let area: f64 = (0..poly.len())
            .map(|i| {
                let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum();
        assert!(area > 0.0);

        let wall = plane_polygon(left.0, left.1, &extent, &[floor, right]);
        assert!(wall.iter().all(|p| (p[1] + 0.15).abs() < 1e-15));
        let zs: Vec<f64> = wall.iter().map(|p| p[2]).collect();
        assert!(zs.iter().fold(f64::MAX, |a, &b| a.min(b)).abs() < 1e-12);
        assert!((zs.iter().fold(f64::MIN, |a, &b| a.max(b)) - 0.004 - margin).abs() < 1e-12);
    }

    #[test]
    fn the_extent_hugs_each_capsule() {
        use super::super::geometry::{RunGeometry, GEOMETRY_FORMAT, GEOMETRY_VERSION};
        use super::super::Frame;
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let rod = RodRecord {
            radius: 0.01,
            length: 1.0,
            material: "m".into(),
            fixed: false,
        };
        let input = ViewerInput {
            title: String::new(),
            geometry: RunGeometry {
                format: GEOMETRY_FORMAT.into(),
                version: GEOMETRY_VERSION,
                gravity: [0.0; 3],
                rods: vec![rod.clone(), rod],
                walls: vec![],
                empty_samples: Vec::new(),
            },
            frames: vec![Frame {
                time: 0.0,
                // rod 0 along x (z turned by 90° about y), rod 1 along z
                positions: vec![[0.0, 0.0, 0.0], [5.0, 0.0, 0.0]],
                quaternions: vec![[0.0, h, 0.0, h], [0.0, 0.0, 0.0, 1.0]],
                speeds: vec![0.0, 0.0],
                present: vec![true, true],
            }],
        };
        let mut input = input;
        // a later frame in which rod 1 is gone: where it would be does not count
        input.frames.push(Frame {
            time: 1.0,
            positions: vec![[0.0, 0.0, 0.0], [100.0, 0.0, 0.0]],
            quaternions: vec![[0.0, h, 0.0, h], [0.0; 4]],
            speeds: vec![0.0, 0.0],
            present: vec![true, false],
        });
        let e = rods_extent(&input);
        let expected = Extent {
            min: [-0.51, -0.01, -0.51],
            max: [5.01, 0.01, 0.51],
        };
        for k in 0..3 {
            assert!((e.min[k] - expected.min[k]).abs() < 1e-12, "{e:?}");
            assert!((e.max[k] - expected.max[k]).abs() < 1e-12, "{e:?}");
        }
    }

    #[test]
    fn a_plane_cut_away_entirely_is_drawn_whole() {
        let extent = Extent {
            min: [-1.0; 3],
            max: [1.0; 3],
        };
        // the cutter keeps only z >= 10, which this floor never reaches
        let poly = plane_polygon(
            [0.0; 3],
            [0.0, 0.0, 1.0],
            &extent,
            &[([0.0, 0.0, 10.0], [0.0, 0.0, 1.0])],
        );
        assert_eq!(poly.len(), 4);
    }
}
