//! Generated meshes for the usual granular-flow containers, each a one-liner for a scene:
//! `WallBuilder::mesh(shapes::drum(0.1, 0.2, 48)?, abs)?`. Lengths in metres, angles in
//! radians, in the wall's own frame (place it with [`super::WallBuilder::pose`]).
//!
//! Every mesh is wound with its normals towards the inside, where the rods are, so it may
//! also be used one-sided ([`super::MeshSides::OneSided`]). Neighbouring pieces share their
//! vertices (a wall's foot is cut where the floor's outline has corners), so there is no
//! T-junction, which would leave a side of one triangle with no neighbour and make a false
//! rim (an edge feature) in the middle of a corner.

use super::mesh::WallMesh;
use crate::error::DemError;
use rapier3d_f64::math::Vector;
use std::f64::consts::TAU;

/// Most segments a round shape may have.
pub const MAX_SEGMENTS: usize = 65_536;

/// An opening in a silo's floor, centred on the silo's axis. In a scene file it is written
/// as `"none"` or an object named by its variant (`{"circle": {"diameter": .., "segments": ..}}`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Orifice {
    /// No opening: a closed floor.
    None,
    /// A slot `width` (m) wide along x across the whole depth of the silo (the outlet of a
    /// quasi-2-D silo).
    Slot {
        /// Width along x (m).
        width: f64,
    },
    /// A rectangle `width` (x) by `depth` (y), strictly inside the floor (m).
    Rectangle {
        /// Width along x (m).
        width: f64,
        /// Depth along y (m).
        depth: f64,
    },
    /// A circle of diameter `diameter` (m) as a polygon of `segments` corners on it.
    Circle {
        /// Diameter (m).
        diameter: f64,
        /// Number of corners (at least 3).
        segments: usize,
    },
}

/// A flat-bottomed silo: a rectangular box `width` (x) by `depth` (y) by `height` (z) (m),
/// open at the top, its floor at z = 0 centred on the origin, with `orifice` in the floor.
/// A quasi-2-D silo is a thin one with a slot: see [`quasi_2d_silo`].
pub fn silo(width: f64, depth: f64, height: f64, orifice: Orifice) -> Result<WallMesh, DemError> {
    positive(width, "silo.width")?;
    positive(depth, "silo.depth")?;
    positive(height, "silo.height")?;
    let (a, b) = (0.5 * width, 0.5 * depth);
    let corner = |sx: f64, sy: f64| Vector::new(sx * a, sy * b, 0.0);
    let mut tris = Vec::new();
    let up = Vector::Z;
    match orifice {
        Orifice::None => {
            let c = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].map(|(x, y)| corner(x, y));
            quad(&mut tris, c, up);
        }
        Orifice::Slot { width: s } => {
            positive(s, "silo.orifice.width")?;
            if s >= width {
                return Err(DemError::invalid(
                    "silo.orifice.width",
                    s,
                    &format!("must be less than the silo's width {width} m"),
                ));
            }
            let h = 0.5 * s;
            for (x0, x1) in [(-a, -h), (h, a)] {
                let p = |x: f64, y: f64| Vector::new(x, y, 0.0);
                quad(&mut tris, [p(x0, -b), p(x1, -b), p(x1, b), p(x0, b)], up);
            }
        }
        Orifice::Rectangle { width: w, depth: d } => {
            positive(w, "silo.orifice.width")?;
            positive(d, "silo.orifice.depth")?;
            for (v, limit, name) in [(w, width, "width"), (d, depth, "depth")] {
                if v >= limit {
                    return Err(DemError::invalid(
                        format!("silo.orifice.{name}"),
                        v,
                        &format!("must be less than the silo's {name} {limit} m"),
                    ));
                }
            }
            let mut rays = outer_corners(a, b, |t| rect_hit(t, 0.5 * w, 0.5 * d));
            for (sx, sy) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)] {
                let inner = Vector::new(sx * 0.5 * w, sy * 0.5 * d, 0.0);
                let angle = inner.y.atan2(inner.x);
                rays.push(Ray {
                    angle,
                    outer: rect_hit(angle, a, b),
                    inner,
                    outer_corner: false,
                    inner_corner: true,
                });
            }
            ring_floor(&mut tris, rays);
        }
        Orifice::Circle { diameter, segments } => {
            positive(diameter, "silo.orifice.diameter")?;
            check_segments(segments, "silo.orifice.segments")?;
            if diameter >= width.min(depth) {
                return Err(DemError::invalid(
                    "silo.orifice.diameter",
                    diameter,
                    &format!("must be less than the floor's {} m", width.min(depth)),
                ));
            }
            let r = 0.5 * diameter;
            let on_circle = |t: f64| Vector::new(r * t.cos(), r * t.sin(), 0.0);
            let mut rays = outer_corners(a, b, on_circle);
            for k in 0..segments {
                let angle = TAU * k as f64 / segments as f64;
                rays.push(Ray {
                    angle,
                    outer: rect_hit(angle, a, b),
                    inner: on_circle(angle),
                    outer_corner: false,
                    inner_corner: true,
                });
            }
            ring_floor(&mut tris, rays);
        }
    }
    // the walls, their feet cut where the floor's outline has corners
    let outline: Vec<Vector> = tris.iter().flatten().copied().collect();
    let lift = Vector::new(0.0, 0.0, height);
    for (axis, side) in [(0, -a), (0, a), (1, -b), (1, b)] {
        let along = 1 - axis;
        let mut foot: Vec<Vector> = outline
            .iter()
            .copied()
            .filter(|p| p[axis] == side)
            .collect();
        foot.sort_by(|p, q| p[along].total_cmp(&q[along]));
        foot.dedup();
        let mut inward = Vector::ZERO;
        inward[axis] = -side.signum();
        for w in foot.windows(2) {
            quad(&mut tris, [w[0], w[1], w[1] + lift, w[0] + lift], inward);
        }
    }
    WallMesh::from_triangles(&tris, None, "silo")
}

/// A quasi-2-D silo: [`silo`] with a slot `orifice_width` (m) wide across its `depth` (y, a
/// few rod diameters).
pub fn quasi_2d_silo(
    width: f64,
    depth: f64,
    height: f64,
    orifice_width: f64,
) -> Result<WallMesh, DemError> {
    silo(
        width,
        depth,
        height,
        Orifice::Slot {
            width: orifice_width,
        },
    )
}

/// A conical hopper: the frustum between an outlet circle of diameter `outlet_diameter` at
/// z = 0 and a top circle of diameter `top_diameter` at z = `height` (m), about the z axis,
/// open at both ends, as `segments` flat panels.
pub fn conical_hopper(
    top_diameter: f64,
    outlet_diameter: f64,
    height: f64,
    segments: usize,
) -> Result<WallMesh, DemError> {
    check_hopper(top_diameter, outlet_diameter, height, "conical_hopper")?;
    check_segments(segments, "conical_hopper.segments")?;
    let ring = |k: usize, d: f64, z: f64| {
        let t = TAU * (k % segments) as f64 / segments as f64;
        Vector::new(0.5 * d * t.cos(), 0.5 * d * t.sin(), z)
    };
    let mut tris = Vec::new();
    for k in 0..segments {
        let (a, b) = (
            ring(k, outlet_diameter, 0.0),
            ring(k + 1, outlet_diameter, 0.0),
        );
        let (c, d) = (
            ring(k + 1, top_diameter, height),
            ring(k, top_diameter, height),
        );
        let middle = (a + b + c + d) * 0.25;
        quad(
            &mut tris,
            [a, b, c, d],
            Vector::new(-middle.x, -middle.y, 0.0),
        );
    }
    WallMesh::from_triangles(&tris, None, "conical_hopper")
}

/// A wedge hopper: two plane walls from an outlet slot `outlet_width` (x) wide at z = 0 to an
/// opening `top_width` wide at z = `height`, across a depth `depth` (y) closed by two
/// vertical trapezoidal end walls (m).
pub fn wedge_hopper(
    top_width: f64,
    outlet_width: f64,
    height: f64,
    depth: f64,
) -> Result<WallMesh, DemError> {
    check_hopper(top_width, outlet_width, height, "wedge_hopper")?;
    positive(depth, "wedge_hopper.depth")?;
    let (o, t, b) = (0.5 * outlet_width, 0.5 * top_width, 0.5 * depth);
    let p = |x: f64, y: f64, z: f64| Vector::new(x, y, z);
    let mut tris = Vec::new();
    for s in [-1.0, 1.0] {
        let plate = [
            p(s * o, -b, 0.0),
            p(s * o, b, 0.0),
            p(s * t, b, height),
            p(s * t, -b, height),
        ];
        quad(&mut tris, plate, Vector::new(-s, 0.0, 0.0));
        let end = [
            p(-o, s * b, 0.0),
            p(o, s * b, 0.0),
            p(t, s * b, height),
            p(-t, s * b, height),
        ];
        quad(&mut tris, end, Vector::new(0.0, -s, 0.0));
    }
    WallMesh::from_triangles(&tris, None, "wedge_hopper")
}

/// The height (m) of a hopper whose walls lean `wall_angle` (rad, in (0, π/2)) from the
/// vertical between an opening `top_width` and an outlet `outlet_width` wide (m):
/// `(top - outlet) / (2 tan θ)`.
pub fn hopper_height(top_width: f64, outlet_width: f64, wall_angle: f64) -> Result<f64, DemError> {
    if !(wall_angle > 0.0 && wall_angle < std::f64::consts::FRAC_PI_2) {
        return Err(DemError::invalid(
            "hopper.wall_angle",
            wall_angle,
            "must be an angle from the vertical in (0, π/2) rad",
        ));
    }
    check_hopper(top_width, outlet_width, 1.0, "hopper")?;
    Ok(0.5 * (top_width - outlet_width) / wall_angle.tan())
}

/// A drum: a cylinder of radius `radius` and length `length` (m) about the y axis, centred
/// on the origin, as `segments` flat panels, closed by two end plates (fans about the axis).
pub fn drum(radius: f64, length: f64, segments: usize) -> Result<WallMesh, DemError> {
    positive(radius, "drum.radius")?;
    positive(length, "drum.length")?;
    check_segments(segments, "drum.segments")?;
    let h = 0.5 * length;
    let ring = |k: usize, y: f64| {
        let t = TAU * (k % segments) as f64 / segments as f64;
        Vector::new(radius * t.cos(), y, radius * t.sin())
    };
    let mut tris = Vec::new();
    for k in 0..segments {
        let (a, b, c, d) = (ring(k, -h), ring(k + 1, -h), ring(k + 1, h), ring(k, h));
        let middle = (a + b) * 0.5;
        quad(
            &mut tris,
            [a, b, c, d],
            Vector::new(-middle.x, 0.0, -middle.z),
        );
        for y in [-h, h] {
            let centre = Vector::new(0.0, y, 0.0);
            triangle(&mut tris, [centre, ring(k, y), ring(k + 1, y)], -centre);
        }
    }
    WallMesh::from_triangles(&tris, None, "drum")
}

/// A ray from the silo's axis across the floor: where it meets the outer rectangle and the
/// hole's outline, and whether either is a corner of its outline.
#[derive(Clone, Copy, Debug)]
struct Ray {
    angle: f64,
    outer: Vector,
    inner: Vector,
    outer_corner: bool,
    inner_corner: bool,
}

/// The floor of a silo with a hole: one quad per pair of consecutive rays. Both outlines are
/// straight between consecutive rays (their corners are rays), so each quad is convex.
fn ring_floor(tris: &mut Vec<[Vector; 3]>, mut rays: Vec<Ray>) {
    for ray in &mut rays {
        if ray.angle < 0.0 {
            ray.angle += TAU;
        }
    }
    rays.sort_by(|p, q| p.angle.total_cmp(&q.angle));
    // a hole corner on an outer corner's ray: one ray, with both corners
    let mut merged: Vec<Ray> = Vec::with_capacity(rays.len());
    for ray in rays {
        match merged.last_mut() {
            Some(last) if ray.angle - last.angle < 1e-12 => {
                if ray.outer_corner {
                    last.outer = ray.outer;
                }
                if ray.inner_corner {
                    last.inner = ray.inner;
                }
            }
            _ => merged.push(ray),
        }
    }
    let n = merged.len();
    for k in 0..n {
        let (r0, r1) = (merged[k], merged[(k + 1) % n]);
        quad(tris, [r0.inner, r0.outer, r1.outer, r1.inner], Vector::Z);
    }
}

/// The four outer corners of the floor as rays, their inner points from `inner`.
fn outer_corners(a: f64, b: f64, inner: impl Fn(f64) -> Vector) -> Vec<Ray> {
    [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)]
        .into_iter()
        .map(|(sx, sy)| {
            let outer = Vector::new(sx * a, sy * b, 0.0);
            let angle = outer.y.atan2(outer.x);
            Ray {
                angle,
                outer,
                inner: inner(angle),
                outer_corner: true,
                inner_corner: false,
            }
        })
        .collect()
}

/// Where the ray from the origin at angle `t` leaves the rectangle of half sides `a`, `b`,
/// with the coordinate of the side it crosses set exactly (so the walls find it).
fn rect_hit(t: f64, a: f64, b: f64) -> Vector {
    let (s, c) = t.sin_cos();
    if c.abs() * b >= s.abs() * a {
        let x = a.copysign(c);
        Vector::new(x, (s * a / c.abs()).clamp(-b, b), 0.0)
    } else {
        let y = b.copysign(s);
        Vector::new((c * b / s.abs()).clamp(-a, a), y, 0.0)
    }
}

/// Two triangles of the planar quad `q` (corners in order around it), wound so their normal
/// points along `facing`.
fn quad(tris: &mut Vec<[Vector; 3]>, q: [Vector; 4], facing: Vector) {
    triangle(tris, [q[0], q[1], q[2]], facing);
    triangle(tris, [q[0], q[2], q[3]], facing);
}

/// The triangle `t`, wound so its normal points along `facing`.
fn triangle(tris: &mut Vec<[Vector; 3]>, [a, b, c]: [Vector; 3], facing: Vector) {
    if (b - a).cross(c - a).dot(facing) >= 0.0 {
        tris.push([a, b, c]);
    } else {
        tris.push([a, c, b]);
    }
}

fn positive(v: f64, field: &str) -> Result<(), DemError> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(DemError::invalid(
            field,
            v,
            "must be a positive length in metres",
        ))
    }
}

fn check_segments(n: usize, field: &str) -> Result<(), DemError> {
    if (3..=MAX_SEGMENTS).contains(&n) {
        Ok(())
    } else {
        Err(DemError::invalid(
            field,
            n,
            &format!("must be from 3 to {MAX_SEGMENTS}"),
        ))
    }
}

fn check_hopper(top: f64, outlet: f64, height: f64, what: &str) -> Result<(), DemError> {
    positive(top, &format!("{what}.top_width"))?;
    positive(outlet, &format!("{what}.outlet_width"))?;
    positive(height, &format!("{what}.height"))?;
    if outlet >= top {
        return Err(DemError::invalid(
            format!("{what}.outlet_width"),
            outlet,
            &format!("must be less than the top width {top} m"),
        ));
    }
    Ok(())
}
