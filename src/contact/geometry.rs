//! Contact geometry of rods (spherocylinders) with each other and with planar walls: closest
//! points of the two axis segments, the overlap of parallel axes, the crossing angle, and the
//! penetration profile along a line contact. Pure geometry: no materials, no forces.

use rapier3d_f64::math::Vector;

/// A rod's axis segment in world space and its radius (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RodAxis {
    /// Centre of the axis segment (the rod's centre of mass).
    pub center: Vector,
    /// Unit direction of the axis.
    pub axis: Vector,
    /// Half of the cylinder length L (m): the segment runs from `-half_length` to `+half_length`.
    pub half_length: f64,
    /// Radius r of the cylinder and the caps (m).
    pub radius: f64,
}

impl RodAxis {
    /// The point of the axis at parameter `s` (m from the centre).
    pub fn point(&self, s: f64) -> Vector {
        self.center + self.axis * s
    }
}

/// Below this `sin²` of the angle between two axes the segments count as parallel for the
/// closest-point computation, whose skew-line formula loses all digits there; the contact then
/// sits at the middle of the axes' common stretch, instead of at whichever end point a generic
/// routine returns.
const PARALLEL_SIN2: f64 = 1e-14;

/// Parameters `(s, t)` (m along each axis from its centre) of the closest points of two axis
/// segments, after Ericson (*Real-Time Collision Detection*, 5.1.9), with the parallel case
/// resolved to the middle of the common stretch.
pub fn closest_axis_parameters(a: &RodAxis, b: &RodAxis) -> (f64, f64) {
    let r = a.center - b.center;
    let c = a.axis.dot(b.axis);
    let d = a.axis.dot(r);
    let e = b.axis.dot(r);
    let denom = 1.0 - c * c;
    let s = if denom > PARALLEL_SIN2 {
        ((c * e - d) / denom).clamp(-a.half_length, a.half_length)
    } else {
        let (lo, hi) = axis_overlap(a, b);
        if hi >= lo {
            0.5 * (lo + hi)
        } else {
            // No common stretch: the end of A nearest to B's projection.
            (-d).clamp(-a.half_length, a.half_length)
        }
    };
    // t for this s, then s again for the clamped t (Ericson's two-step clamp).
    let t = (e + c * s).clamp(-b.half_length, b.half_length);
    let s = (c * t - d).clamp(-a.half_length, a.half_length);
    (s, t)
}

/// The stretch `[lo, hi]` of A's axis (parameters in m) that B's axis projects onto; empty
/// (`hi < lo`) when the projections do not meet. Its length is the `L` of eqs 12-13 for two
/// parallel rods that overlap only in part.
pub fn axis_overlap(a: &RodAxis, b: &RodAxis) -> (f64, f64) {
    let mid = (b.center - a.center).dot(a.axis);
    let reach = b.half_length * b.axis.dot(a.axis).abs();
    let lo = (mid - reach).max(-a.half_length);
    let hi = (mid + reach).min(a.half_length);
    (lo, hi)
}

/// Which parts of two rods meet at their closest points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RodRodParts {
    /// Both closest points are at axis ends: cap on cap.
    CapCap,
    /// A's closest point is at an end (A's cap), B's is inside B's cylinder.
    CapOfACylinderOfB,
    /// B's cap on A's cylinder.
    CapOfBCylinderOfA,
    /// Both inside the cylinders, crossing at `angle` (rad, in [0, π/2]).
    Cylinders {
        /// Angle between the axes (rad).
        angle: f64,
    },
}

/// The closest-point contact of two rods.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RodRodContact {
    /// Which parts meet.
    pub parts: RodRodParts,
    /// Closest-point parameters on A and B (m from the centres).
    pub s: f64,
    /// See `s`.
    pub t: f64,
    /// Unit normal, pointing from B towards A.
    pub normal: Vector,
    /// Overlap `δ = r_A + r_B - d` at the closest points (m), positive in contact.
    pub overlap: f64,
    /// Contact point, midway through the overlap.
    pub point: Vector,
}

/// Tolerance (relative to the radius) within which a closest point counts as an axis end.
const END_TOLERANCE: f64 = 1e-9;

/// Closest-point contact of rods A and B, or `None` if they do not touch.
pub fn rod_rod_contact(a: &RodAxis, b: &RodAxis) -> Option<RodRodContact> {
    let (s, t) = closest_axis_parameters(a, b);
    let (pa, pb) = (a.point(s), b.point(t));
    let gap = pa - pb;
    let d = gap.length();
    let overlap = a.radius + b.radius - d;
    if overlap <= 0.0 {
        return None;
    }
    let normal = if d > 0.0 {
        gap / d
    } else {
        any_perpendicular(a.axis)
    };
    let a_end = s.abs() >= a.half_length - END_TOLERANCE * a.radius;
    let b_end = t.abs() >= b.half_length - END_TOLERANCE * b.radius;
    let parts = match (a_end, b_end) {
        (true, true) => RodRodParts::CapCap,
        (true, false) => RodRodParts::CapOfACylinderOfB,
        (false, true) => RodRodParts::CapOfBCylinderOfA,
        (false, false) => RodRodParts::Cylinders {
            angle: a.axis.dot(b.axis).abs().min(1.0).acos(),
        },
    };
    let point = pb + normal * (b.radius - 0.5 * overlap);
    Some(RodRodContact {
        parts,
        s,
        t,
        normal,
        overlap,
        point,
    })
}

/// A unit vector perpendicular to `v`.
pub fn any_perpendicular(v: Vector) -> Vector {
    let other = if v.x.abs() < 0.9 {
        Vector::X
    } else {
        Vector::Y
    };
    v.cross(other).normalize()
}

/// Penetration along a straight stretch of contact of length `length` (m), linear from
/// `start` (m) at one end to `end` (m) at the other; only the positive part is loaded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineProfile {
    /// Integral of the positive penetration over the stretch (m²).
    pub integral: f64,
    /// Integral of its square (m³), for the stored energy of a linear line law.
    pub integral_sq: f64,
    /// Length of the loaded part (m).
    pub loaded_length: f64,
    /// Position of the centroid of the loaded penetration, from the start (m).
    pub centroid: f64,
}

/// The loaded part of a linear penetration profile (see [`LineProfile`]); `None` if no part
/// of the stretch penetrates.
pub fn line_profile(start: f64, end: f64, length: f64) -> Option<LineProfile> {
    if length <= 0.0 || (start <= 0.0 && end <= 0.0) {
        return None;
    }
    if start >= 0.0 && end >= 0.0 {
        let sum = start + end;
        return Some(LineProfile {
            integral: 0.5 * length * sum,
            integral_sq: length * (start * start + start * end + end * end) / 3.0,
            loaded_length: length,
            centroid: length * (start + 2.0 * end) / (3.0 * sum),
        });
    }
    // One end penetrates: a triangle from that end to the zero crossing.
    let (deep, shallow, from_start) = if start > 0.0 {
        (start, end, true)
    } else {
        (end, start, false)
    };
    let reach = length * deep / (deep - shallow);
    let centroid = if from_start {
        reach / 3.0
    } else {
        length - reach / 3.0
    };
    Some(LineProfile {
        integral: 0.5 * deep * reach,
        integral_sq: deep * deep * reach / 3.0,
        loaded_length: reach,
        centroid,
    })
}

/// The penetration profile along `[lo, hi]` through three samples: the two ends and `mid`
/// (inside), linear in between; `None` if nothing penetrates. Positions are from `lo`.
pub fn line_profile_3(lo: (f64, f64), mid: (f64, f64), hi: (f64, f64)) -> Option<LineProfile> {
    let first = line_profile(lo.1, mid.1, mid.0 - lo.0);
    let second = line_profile(mid.1, hi.1, hi.0 - mid.0).map(|p| LineProfile {
        centroid: p.centroid + (mid.0 - lo.0),
        ..p
    });
    match (first, second) {
        (Some(p), None) | (None, Some(p)) => Some(p),
        (None, None) => None,
        (Some(p), Some(q)) => {
            let integral = p.integral + q.integral;
            Some(LineProfile {
                integral,
                integral_sq: p.integral_sq + q.integral_sq,
                loaded_length: p.loaded_length + q.loaded_length,
                centroid: (p.integral * p.centroid + q.integral * q.centroid) / integral,
            })
        }
    }
}

/// A rod on a plane wall: the line part along the cylinder's lowest generator and the deepest
/// points of its two ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RodWallContact {
    /// Outward unit normal of the wall (from the wall towards the rod).
    pub normal: Vector,
    /// The cylinder's line contact, if the lowest generator penetrates the wall.
    pub line: Option<WallLine>,
    /// The two caps' point contacts (at the axis ends `-L/2` and `+L/2`).
    pub caps: [Option<WallCap>; 2],
}

/// The line part of a rod-wall contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallLine {
    /// The penetration profile along the generator (length L).
    pub profile: LineProfile,
    /// Point of the generator at the profile's centroid, on the wall side of the overlap.
    pub point: Vector,
    /// Largest penetration of the generator (m).
    pub max_overlap: f64,
}

/// An end's part of a rod-wall contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallCap {
    /// Depth of the end's deepest point below the wall (m).
    pub overlap: f64,
    /// Contact point (the deepest point, moved up by half the overlap).
    pub point: Vector,
}

/// Contact of a rod with the plane through `plane_point` with outward unit normal `normal`,
/// or `None` if the rod is clear of it.
///
/// The rod touches the wall with the lowest generator of its cylinder (a straight line of
/// length L at distance r from the axis, penetration varying linearly along it) and with the
/// deepest points of its two ends (on the hemisphere where the cap faces the wall, else on the
/// rim). Both parts are always evaluated and their forces add: each is a function of the depth
/// of its own points alone, so the total force is conservative and continuous through every
/// change of posture. Lying flat, the line part carries the paper's line law (eqs 3-5) and the
/// two ends add their own Hertz contacts (eq 9), `2 k_9 δ^1.5`, which is 1e-4 of the line force
/// at the overlap of the rod's weight and 2e-3 at an impact overlap of 1 µm; tilted past
/// `acos(1 - δ/r)` the generator is clear and the cap law alone remains.
pub fn rod_wall_contact(
    rod: &RodAxis,
    plane_point: Vector,
    normal: Vector,
) -> Option<RodWallContact> {
    let h = rod.half_length;
    let r = rod.radius;
    let z_center = (rod.center - plane_point).dot(normal);
    let dz = rod.axis.dot(normal); // sin of the tilt, signed
    let z = [z_center - h * dz, z_center + h * dz];
    if z[0].min(z[1]) >= r {
        return None;
    }
    let cos_tilt = (1.0 - dz * dz).max(0.0).sqrt();
    // The generator's penetration at each end, and its offset from the axis.
    let gen = [r * cos_tilt - z[0], r * cos_tilt - z[1]];
    let down = if cos_tilt > 0.0 {
        -(normal - rod.axis * dz) / cos_tilt
    } else {
        Vector::ZERO
    };
    let line = line_profile(gen[0], gen[1], 2.0 * h).map(|profile| {
        let s = -h + profile.centroid;
        let depth_at = gen[0] + (gen[1] - gen[0]) * profile.centroid / (2.0 * h);
        WallLine {
            profile,
            point: rod.point(s) + down * r + normal * (0.5 * depth_at.max(0.0)),
            max_overlap: gen[0].max(gen[1]),
        }
    });
    let mut caps = [None, None];
    for (i, cap) in caps.iter_mut().enumerate() {
        if h == 0.0 && i == 1 {
            break; // no cylinder (L = 0): the two caps are one sphere, counted once
        }
        let outward = if i == 0 { -rod.axis } else { rod.axis };
        // The end's deepest point: on the hemisphere if the cap faces the wall, else the rim,
        // where the generator ends (so the depth is continuous as the cap turns away).
        let depth = if h == 0.0 || outward.dot(normal) <= 0.0 {
            r - z[i]
        } else {
            gen[i]
        };
        if depth > 0.0 {
            let end = rod.point(if i == 0 { -h } else { h });
            let deepest = if h == 0.0 || outward.dot(normal) <= 0.0 {
                end - normal * r
            } else {
                end + down * r
            };
            *cap = Some(WallCap {
                overlap: depth,
                point: deepest + normal * (0.5 * depth),
            });
        }
    }
    if line.is_none() && caps.iter().all(Option::is_none) {
        return None;
    }
    Some(RodWallContact { normal, line, caps })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rod(center: Vector, axis: Vector) -> RodAxis {
        RodAxis {
            center,
            axis: axis.normalize(),
            half_length: 0.05,
            radius: 0.002,
        }
    }

    #[test]
    fn parallel_axes_meet_in_the_middle_of_their_common_stretch() {
        let a = rod(Vector::ZERO, Vector::X);
        let b = rod(Vector::new(0.03, 0.0039, 0.0), Vector::X);
        let c = rod_rod_contact(&a, &b).unwrap();
        // common stretch on A: [-0.02, 0.05], middle 0.015
        assert!((c.s - 0.015).abs() < 1e-15 && (c.t + 0.015).abs() < 1e-15);
        assert!((c.overlap - 1e-4).abs() < 1e-15);
        assert!(matches!(c.parts, RodRodParts::Cylinders { angle } if angle == 0.0));
        let (lo, hi) = axis_overlap(&a, &b);
        assert!((hi - lo - 0.07).abs() < 1e-15);
    }

    #[test]
    fn crossing_caps_and_ends_are_classified() {
        let a = rod(Vector::ZERO, Vector::X);
        // crossing at 90°, 3.9 mm apart
        let b = rod(Vector::new(0.01, 0.0, 0.0039), Vector::Y);
        let c = rod_rod_contact(&a, &b).unwrap();
        assert!(
            matches!(c.parts, RodRodParts::Cylinders { angle } if (angle - std::f64::consts::FRAC_PI_2).abs() < 1e-12)
        );
        assert!((c.normal - Vector::new(0.0, 0.0, -1.0)).length() < 1e-12);
        // B's cap on A's cylinder (a T)
        let b = rod(Vector::new(0.0, 0.0539, 0.0), Vector::Y);
        let c = rod_rod_contact(&a, &b).unwrap();
        assert_eq!(c.parts, RodRodParts::CapOfBCylinderOfA);
        // end to end
        let b = rod(Vector::new(0.1039, 0.0, 0.0), Vector::X);
        assert_eq!(rod_rod_contact(&a, &b).unwrap().parts, RodRodParts::CapCap);
        assert!(rod_rod_contact(&a, &rod(Vector::new(0.1041, 0.0, 0.0), Vector::X)).is_none());
    }

    #[test]
    fn skew_closest_points_are_perpendicular_to_both_axes() {
        let a = rod(Vector::new(0.001, -0.002, 0.0), Vector::new(1.0, 0.2, 0.1));
        let b = rod(Vector::new(0.0, 0.001, 0.003), Vector::new(-0.3, 1.0, 0.05));
        let (s, t) = closest_axis_parameters(&a, &b);
        let g = a.point(s) - b.point(t);
        assert!(g.dot(a.axis).abs() < 1e-15 && g.dot(b.axis).abs() < 1e-15);
    }

    #[test]
    fn line_profile_areas_and_centroids() {
        let p = line_profile(1.0, 1.0, 2.0).unwrap();
        assert_eq!((p.integral, p.loaded_length, p.centroid), (2.0, 2.0, 1.0));
        let p = line_profile(2.0, -2.0, 4.0).unwrap();
        assert_eq!((p.integral, p.loaded_length), (2.0, 2.0));
        assert!((p.centroid - 2.0 / 3.0).abs() < 1e-15);
        let p = line_profile(-1.0, 3.0, 4.0).unwrap();
        assert!((p.centroid - (4.0 - 1.0)).abs() < 1e-15);
        assert!(line_profile(-1.0, 0.0, 1.0).is_none());
    }

    #[test]
    fn flat_rod_on_wall_is_line_and_ends_tilted_is_one_cap() {
        let n = Vector::Z;
        let flat = rod(Vector::new(0.0, 0.0, 0.002 - 1e-6), Vector::X);
        let c = rod_wall_contact(&flat, Vector::ZERO, n).unwrap();
        let line = c.line.unwrap();
        assert!((line.profile.integral / 0.1 - 1e-6).abs() < 1e-18);
        // both ends' deepest points, as deep as the generator
        assert!(c
            .caps
            .iter()
            .all(|c| c.is_some_and(|c| (c.overlap - 1e-6).abs() < 1e-15)));
        // tilted 10°, lower end 1 µm deep
        let t = 10f64.to_radians();
        let axis = Vector::new(t.cos(), 0.0, t.sin());
        let center = Vector::new(0.0, 0.0, 0.002 - 1e-6 + 0.05 * t.sin());
        let c = rod_wall_contact(&rod(center, axis), Vector::ZERO, n).unwrap();
        assert!(c.line.is_none() && c.caps[1].is_none());
        let cap = c.caps[0].unwrap();
        assert!((cap.overlap - 1e-6).abs() < 1e-15);
        assert!((cap.point.z + 0.5e-6).abs() < 1e-12);
    }
}
