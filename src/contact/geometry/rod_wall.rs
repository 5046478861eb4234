//! A rod on a wall: on a face (Fig 2: the cylinder's line, eqs 3-5, and the caps, eqs 8-9),
//! on an edge, on a vertex.
//!
//! **Face.** The part of the rod's axis over the face's polygon ([`Face::clip`]) touches the
//! face with the lowest generator of its cylinder (a straight line at distance r from the
//! axis, penetration varying linearly along it) and with the deepest points of those of its
//! two ends that lie over the face (on the hemisphere where the cap faces the wall, else on
//! the rim). Both are always evaluated and their forces add: each is a function of the depth
//! of its own points alone, so the force is conservative and continuous from lying flat to
//! standing on a cap. The line's spring per unit length is that of eq 4 for the rod's whole
//! cylinder length L, so a rod half over the face carries half the force, and a face cut into
//! coplanar triangles carries a rod exactly as one face would.
//!
//! **Edge.** The part of the axis in the edge's region (outside both adjacent faces) is at
//! distance ρ(s) from the edge line, with penetration `r - ρ(s)`. A rod along the edge lies on
//! it as on a line (the line law on that penetration profile); a rod crossing the edge touches
//! it at one point, which carries eq 9, the cap-on-wall law with the rod's own curvature, as
//! DEM codes treat sharp mesh edges (LIGGGHTS: an edge contact is a flat-wall contact at the
//! closest point). Between the two, the line validity of [`super::blend::line_validity`]
//! blends them by the loaded length. **Vertex.** The deepest point of the axis part in the
//! vertex's region carries eq 9.

use super::blend::{line_validity, smoothstep, BLEND_OVERLAP};
use super::features::{Edge, Face, Vertex};
use super::segment::{line_profile, line_profile_3, RodAxis};
use super::{Contact, LinePart, PointPart};
use crate::contact::pattern::ContactPattern;
use crate::contact::stiffness::cap_wall_stiffness;
use rapier3d_f64::math::Vector;

/// Contact of a rod with a face, or `None` if the rod is clear of it.
pub fn rod_face_contact(rod: &RodAxis, face: &Face) -> Option<Contact> {
    rod_face_contact_over(rod, face, false)
}

/// [`rod_face_contact`], told whether the rod's whole axis is known to lie over the face's
/// polygon with both ends more than [`cap_patch`] inside its sides (`inside`, see
/// [`face_inside_margin`]): the polygon's tests are then skipped, with the same result. The
/// caller vouches for `inside` with an allowance for the rounding of the polygon's distances
/// (the pipeline's is 1e-12 of the coordinates' magnitude); without it, a rod a hair over the
/// patch could get a cap the tests would have faded.
pub fn rod_face_contact_over(rod: &RodAxis, face: &Face, inside: bool) -> Option<Contact> {
    let h = rod.half_length;
    let r = rod.radius;
    let mut normal = face.normal;
    let mut z_center = (rod.center - face.point).dot(normal);
    if face.two_sided && z_center < 0.0 {
        normal = -normal;
        z_center = -z_center;
    }
    let dz = rod.axis.dot(normal); // sin of the tilt, signed
    if z_center - h * dz.abs() >= r {
        return None;
    }
    // only the part of the axis in front of the face touches it: a rod behind a one-sided face
    // is on the far side of the wall (inside a solid box, across the bottom face). No such
    // part leaves the caps to decide on their own: an end exactly on a side that the face
    // owns ([`Face::contains`]) is the face's even where rounding clips the axis to nothing.
    let over = if inside {
        Some((-h, h))
    } else {
        face.clip(rod)
    };
    let stretch = over.and_then(|(s0, s1)| {
        if dz != 0.0 {
            let crossing = -z_center / dz;
            let (s0, s1) = if dz > 0.0 {
                (s0.max(crossing), s1)
            } else {
                (s0, s1.min(crossing))
            };
            (s0 <= s1).then_some((s0, s1))
        } else {
            (z_center >= 0.0).then_some((s0, s1))
        }
    });
    let cos_tilt = (1.0 - dz * dz).max(0.0).sqrt();
    let height = |s: f64| z_center + s * dz;
    // the generator's penetration, and its offset from the axis
    let generator = |s: f64| r * cos_tilt - height(s);
    let down = if cos_tilt > 0.0 {
        -(normal - rod.axis * dz) / cos_tilt
    } else {
        Vector::ZERO
    };
    let line = stretch.and_then(|(s0, s1)| {
        line_profile(generator(s0), generator(s1), s1 - s0).map(|profile| (s0, profile))
    });
    let line = line.map(|(s0, profile)| {
        let s = s0 + profile.centroid;
        let depth = generator(s).max(0.0);
        LinePart {
            center: rod.point(s) + down * r + normal * (0.5 * depth),
            direction: rod.axis,
            stiffness_length: 2.0 * h,
            effective_radius: r,
            profile,
            spring: super::LineSpring::Unknown,
            weight: 1.0,
            spots: None,
        }
    });
    let k9 = cap_wall_stiffness(r, 1.0);
    let mut points = [None, None];
    for (i, part) in points.iter_mut().enumerate() {
        if h == 0.0 && i == 1 {
            break; // no cylinder (L = 0): the two caps are one sphere, counted once
        }
        let s = if i == 0 { -h } else { h };
        let end = rod.point(s);
        let (over, fade) = if inside {
            (true, f64::INFINITY)
        } else {
            face.contains_and_fade(end)
        };
        if !over || height(s) < 0.0 {
            continue;
        }
        let outward = if i == 0 { -rod.axis } else { rod.axis };
        // The end's deepest point: on the hemisphere if the cap faces the wall, else the rim,
        // where the generator ends (so the depth is continuous as the cap turns away).
        let faces_wall = h == 0.0 || outward.dot(normal) <= 0.0;
        let (depth, deepest) = if faces_wall {
            (r - height(s), end - normal * r)
        } else {
            (generator(s), end + down * r)
        };
        // Near the polygon's side the cap's patch runs over the side, where the edge beyond
        // carries the same spot (its deepest point is at the side, as deep): the cap fades out
        // over its patch radius, sized at the reference overlap, so the two are never counted
        // twice and the force is continuous as the end crosses the side. A side shared with a
        // coplanar neighbour has no edge beyond: the neighbour takes the whole cap as the end
        // crosses, so there is no fade.
        let patch = cap_patch(r);
        // a whole patch inside: weight 1 without the division (`fade / patch` >= 1 there)
        let weight = if fade >= patch {
            1.0
        } else {
            smoothstep(fade / patch)
        };
        if depth > 0.0 && weight > 0.0 {
            *part = Some(PointPart {
                point: deepest + normal * (0.5 * depth),
                overlap: depth,
                stiffness_per_modulus: k9,
                weight,
                normal: None,
            });
        }
    }
    if line.is_none() && points.iter().all(Option::is_none) {
        return None;
    }
    let overlap = points
        .iter()
        .flatten()
        .map(|p| p.overlap)
        .chain(
            stretch
                .filter(|_| line.is_some())
                .map(|(s0, s1)| generator(s0).max(generator(s1))),
        )
        .fold(0.0, f64::max);
    let pattern = if line.is_some() {
        ContactPattern::CylinderWall
    } else {
        ContactPattern::CapWall
    };
    Some(Contact {
        pattern,
        normal,
        overlap,
        line,
        points,
    })
}

/// How far (m) the rod's axis could move and keep [`rod_face_contact_over`]'s `inside`: how
/// far its ends are inside the face's sides ([`Face::axis_inside_distance`]) beyond a cap
/// patch, less `rounding` (m, the margin the caller keeps for the rounding of the two
/// distances, its own and the polygon tests'); 0 or less if not inside.
pub fn face_inside_margin(rod: &RodAxis, face: &Face, rounding: f64) -> f64 {
    face.axis_inside_distance(rod) - cap_patch(rod.radius) - rounding
}

/// The radius (m) of a cap's Hertz patch on a wall at the blends' reference overlap:
/// `sqrt(r δ_ref)`, `δ_ref` = [`BLEND_OVERLAP`] r.
pub fn cap_patch(r: f64) -> f64 {
    r * BLEND_OVERLAP.sqrt()
}

/// Contact of a rod with an edge, or `None`. `line_half_width` (m) is the smallest half-width
/// the line law may assume (see [`super::rod_rod::rod_rod_contact`]).
pub fn rod_edge_contact(rod: &RodAxis, edge: &Edge, line_half_width: f64) -> Option<Contact> {
    let (s0, s1) = edge.clip(rod)?;
    let e = edge.direction;
    let rel = rod.center - edge.start;
    // offset of the axis point from the edge line: w(s) = w0 + s w1, |w| has its minimum at
    // s_min, and the penetration r - |w(s)| is positive within s_min ± reach
    let w0 = rel - e * rel.dot(e);
    let w1 = rod.axis - e * rod.axis.dot(e);
    let w1_sq = w1.length_squared();
    let r = rod.radius;
    let (s_min, reach) = if w1_sq > 0.0 {
        let s_min = -w0.dot(w1) / w1_sq;
        let closest_sq = (w0 + w1 * s_min).length_squared();
        (s_min, ((r * r - closest_sq).max(0.0) / w1_sq).sqrt())
    } else {
        (0.5 * (s0 + s1), f64::INFINITY)
    };
    let (lo, hi) = ((s_min - reach).max(s0), (s_min + reach).min(s1));
    if hi < lo {
        return None;
    }
    let s_near = s_min.clamp(lo, hi);
    let offset = |s: f64| w0 + w1 * s;
    let depth = |s: f64| r - offset(s).length();
    let overlap = depth(s_near);
    if overlap <= 0.0 {
        return None;
    }
    let w = offset(s_near);
    let normal = if w.length() > 0.0 {
        w.normalize()
    } else {
        super::any_perpendicular(e)
    };
    let near = rod.point(s_near) - w; // the edge point
    let point = near + normal * (0.5 * overlap);
    let line =
        line_profile_3((lo, depth(lo)), (s_near, overlap), (hi, depth(hi))).and_then(|profile| {
            let half_width = (2.0 * r * overlap).sqrt().max(line_half_width);
            let weight = line_validity(profile.loaded_length, half_width);
            (weight > 0.0).then(|| {
                let s = lo + profile.centroid;
                let mean = profile.integral / profile.loaded_length;
                LinePart {
                    center: rod.point(s) - normal * (r - 0.5 * mean),
                    direction: rod.axis,
                    stiffness_length: 2.0 * rod.half_length,
                    effective_radius: r,
                    profile,
                    spring: super::LineSpring::Unknown,
                    weight,
                    spots: None,
                }
            })
        });
    let line_weight = line.map_or(0.0, |l| l.weight);
    let point_weight = 1.0 - line_weight;
    let points = [
        (point_weight > 0.0).then_some(PointPart {
            point,
            overlap,
            stiffness_per_modulus: cap_wall_stiffness(rod.radius, 1.0),
            weight: point_weight,
            normal: None,
        }),
        None,
    ];
    let pattern = if line_weight >= 0.5 {
        ContactPattern::CylinderWall
    } else {
        ContactPattern::CapWall
    };
    Some(Contact {
        pattern,
        normal,
        overlap,
        line,
        points,
    })
}

/// Contact of a rod with a vertex, or `None`.
pub fn rod_vertex_contact(rod: &RodAxis, vertex: &Vertex) -> Option<Contact> {
    let (s0, s1) = vertex.clip(rod)?;
    let s = (vertex.position - rod.center).dot(rod.axis).clamp(s0, s1);
    let gap = rod.point(s) - vertex.position;
    let distance = gap.length();
    let overlap = rod.radius - distance;
    if overlap <= 0.0 || distance == 0.0 {
        return None;
    }
    let normal = gap / distance;
    Some(Contact {
        pattern: ContactPattern::CapWall,
        normal,
        overlap,
        line: None,
        points: [
            Some(PointPart {
                point: vertex.position + normal * (0.5 * overlap),
                overlap,
                stiffness_per_modulus: cap_wall_stiffness(rod.radius, 1.0),
                weight: 1.0,
                normal: None,
            }),
            None,
        ],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: f64 = 0.002;

    fn rod(center: Vector, axis: Vector) -> RodAxis {
        RodAxis {
            center,
            axis: axis.normalize(),
            half_length: 0.05,
            radius: R,
        }
    }

    #[test]
    fn flat_rod_on_a_plane_is_line_and_ends_tilted_is_one_cap() {
        let plane = Face::plane(Vector::ZERO, Vector::Z);
        let flat = rod(Vector::new(0.0, 0.0, R - 1e-6), Vector::X);
        let c = rod_face_contact(&flat, &plane).unwrap();
        let line = c.line.unwrap();
        assert!((line.profile.integral / 0.1 - 1e-6).abs() < 1e-18);
        assert!(c
            .points
            .iter()
            .all(|p| p.is_some_and(|p| (p.overlap - 1e-6).abs() < 1e-15)));
        // tilted 10°, lower end 1 µm deep
        let t = 10f64.to_radians();
        let axis = Vector::new(t.cos(), 0.0, t.sin());
        let center = Vector::new(0.0, 0.0, R - 1e-6 + 0.05 * t.sin());
        let c = rod_face_contact(&rod(center, axis), &plane).unwrap();
        assert!(c.line.is_none() && c.points[1].is_none());
        let cap = c.points[0].unwrap();
        assert!((cap.overlap - 1e-6).abs() < 1e-15);
        assert!((cap.point.z + 0.5e-6).abs() < 1e-12);
        assert_eq!(c.pattern, ContactPattern::CapWall);
    }

    /// A rod known to lie over a face ([`rod_face_contact_over`] with `inside`) gets the same
    /// contact as from the polygon's tests while its ends stay within the room that
    /// [`face_inside_margin`] gave it: rods lying, tilted and standing, their ends from a patch
    /// and a hair to two patches inside a rectangle's sides, each moved by a rigid motion whose
    /// ends travel up to 0.999 of that room (the pipeline's rounding margin as the caller's).
    #[test]
    fn a_rod_known_to_be_over_a_face_gets_the_polygon_tests_answer() {
        // the x sides at ±5 cm, the y sides far
        let side = 0.05;
        let corners = [
            Vector::new(-side, -0.2, 0.0),
            Vector::new(side, -0.2, 0.0),
            Vector::new(side, 0.2, 0.0),
            Vector::new(-side, 0.2, 0.0),
        ];
        let face = Face::polygon(&corners, Vector::Z);
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let patch = cap_patch(R);
        let (mut compared, mut small_rooms) = (0, 0);
        for k in 0..4000 {
            let tilt = [0.0, 0.01, 0.3, 1.5][k % 4] * next();
            let turn = std::f64::consts::TAU * next();
            let axis = Vector::new(tilt.cos() * turn.cos(), tilt.cos() * turn.sin(), tilt.sin());
            let reach = 0.05 * axis.x.abs();
            // the nearer end from a hair over a patch to two patches inside an x side
            let hair = [1e-9, 1e-6, 1e-3, 1.0][(k / 4) % 4];
            let inside = patch * (1.0 + hair * next());
            let x = (side - inside - reach) * if next() < 0.5 { 1.0 } else { -1.0 };
            let depth = 1e-6 * next();
            let z = R - depth + 0.05 * tilt.sin();
            let r = rod(Vector::new(x, 0.5 * side * (next() - 0.5), z), axis);
            let rounding = 1e-12 * (r.center.abs().max_element() + 0.05 + R + face.magnitude());
            let room = face_inside_margin(&r, &face, rounding);
            if room <= 0.0 {
                continue;
            }
            if room < 1e-6 * patch {
                small_rooms += 1;
            }
            // a turn about a random axis through the centre and a shift, the ends moving at
            // most `0.999 room`
            let angle = 0.999 * room / 0.05 * next();
            let spin = rapier3d_f64::math::Rotation::from_scaled_axis(
                Vector::new(next() - 0.5, next() - 0.5, next() - 0.5).normalize() * angle,
            );
            let shift = Vector::new(next() - 0.5, next() - 0.5, next() - 0.5).normalize()
                * (0.999 * room - 0.05 * angle).max(0.0)
                * next();
            let moved = rod(r.center + shift, spin * r.axis);
            let ends_moved = [-0.05, 0.05]
                .map(|s| (moved.point(s) - r.point(s)).length())
                .into_iter()
                .fold(0.0, f64::max);
            assert!(ends_moved < room, "{ends_moved} {room}");
            assert_eq!(
                rod_face_contact_over(&moved, &face, true),
                rod_face_contact(&moved, &face),
                "rod {k}: {moved:?}"
            );
            compared += 1;
        }
        assert!(
            compared > 2500 && small_rooms > 500,
            "{compared} {small_rooms}"
        );
    }

    /// A square cut along its diagonal into two triangles that share that side (closed on
    /// one, continued on both): a flat rod whose end lies on or beside the diagonal has that
    /// cap carried once, with full weight, by exactly one of the two, as on the whole square.
    #[test]
    fn a_cap_on_the_side_shared_by_coplanar_triangles_is_carried_once_in_full() {
        let [a, b, c, d] = [
            Vector::new(0.0, 0.0, 0.0),
            Vector::new(1.0, 0.0, 0.0),
            Vector::new(1.0, 1.0, 0.0),
            Vector::new(0.0, 1.0, 0.0),
        ];
        let mut lower = Face::polygon(&[a, b, c], Vector::Z);
        let mut upper = Face::polygon(&[a, c, d], Vector::Z);
        lower.boundary[2].continued = true; // c -> a
        upper.boundary[0].continued = true; // a -> c
        upper.boundary[0].closed = false;
        let square = Face::polygon(&[a, b, c, d], Vector::Z);
        for (offset, from) in [-1e-4, -1e-9, 0.0, 1e-9, 1e-4]
            .into_iter()
            .flat_map(|o| [(o, -Vector::Y), (o, Vector::Y)])
        {
            // the rod's end at (0.5 + offset, 0.5) on or beside the diagonal x = y, its axis
            // from the lower triangle (which owns the diagonal) or from the upper one
            let end = Vector::new(0.5 + offset, 0.5, R - 1e-6);
            let r = rod(end + from * 0.05, -from);
            let caps: Vec<PointPart> = [lower, upper]
                .iter()
                .filter_map(|f| rod_face_contact(&r, f))
                .flat_map(|c| c.points.into_iter().flatten())
                .filter(|p| (p.point.y - 0.5).abs() < 1e-9)
                .collect();
            let whole = rod_face_contact(&r, &square).unwrap().points[1].unwrap();
            assert_eq!(caps.len(), 1, "offset {offset}, from {from}: {caps:?}");
            assert_eq!(caps[0].weight, whole.weight, "offset {offset}");
            assert_eq!(caps[0].weight, 1.0);
        }
    }

    /// A rod lying across the edge of a square face: the face carries the part over it, the
    /// edge the rest, at the edge.
    #[test]
    fn a_rod_over_an_edge_is_carried_by_the_face_and_the_edge() {
        let corners = [
            Vector::new(-1.0, -1.0, 0.0),
            Vector::new(0.0, -1.0, 0.0),
            Vector::new(0.0, 1.0, 0.0),
            Vector::new(-1.0, 1.0, 0.0),
        ];
        let face = Face::polygon(&corners, Vector::Z);
        // the face's side at x = 0 and the box side below it (normal +x)
        let edge = Edge::new(
            Vector::new(0.0, -1.0, 0.0),
            Vector::new(0.0, 1.0, 0.0),
            &[-Vector::X, -Vector::Z],
        );
        let r = rod(Vector::new(0.01, 0.0, R - 1e-7), Vector::X);
        let on_face = rod_face_contact(&r, &face).unwrap();
        let supported = on_face.line.unwrap().profile.loaded_length;
        assert!((supported - 0.04).abs() < 1e-12, "{supported}");
        // only the end at x = -0.04 is over the face
        assert!(on_face.points[0].is_some() && on_face.points[1].is_none());
        let on_edge = rod_edge_contact(&r, &edge, 0.0).unwrap();
        let p = on_edge.points[0].unwrap();
        assert!((p.overlap - 1e-7).abs() < 1e-15);
        assert!(p.point.x.abs() < 1e-12 && on_edge.line.is_none());
        assert!((on_edge.normal - Vector::Z).length() < 1e-9);
    }
}
