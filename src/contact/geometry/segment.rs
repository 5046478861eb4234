//! Segments and profiles: a rod's axis segment, the closest points of two axis segments, the
//! stretch where two axes overlap, and the penetration profile along a line contact. Pure
//! geometry: no materials, no forces.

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
pub(crate) const PARALLEL_SIN2: f64 = 1e-14;

/// Whether [`closest_axis_parameters`] takes two axes whose cosine is `cos` as skew, by
/// Ericson's formula (`1 - cos²` above [`PARALLEL_SIN2`]), else as parallel. The pair bound
/// of the pipeline's walk asks the same, to know how the distance it keeps was measured.
pub(crate) fn measured_as_skew(cos: f64) -> bool {
    1.0 - cos * cos > PARALLEL_SIN2
}

/// Parameters `(s, t)` (m along each axis from its centre) of the closest points of two axis
/// segments, after Ericson (*Real-Time Collision Detection*, 5.1.9), with the parallel case
/// resolved to the middle of the common stretch.
pub fn closest_axis_parameters(a: &RodAxis, b: &RodAxis) -> (f64, f64) {
    let r = a.center - b.center;
    let c = a.axis.dot(b.axis);
    let d = a.axis.dot(r);
    let e = b.axis.dot(r);
    let s = if measured_as_skew(c) {
        ((c * e - d) / (1.0 - c * c)).clamp(-a.half_length, a.half_length)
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
        let (s, t) = closest_axis_parameters(&a, &b);
        // common stretch on A: [-0.02, 0.05], middle 0.015
        assert!((s - 0.015).abs() < 1e-15 && (t + 0.015).abs() < 1e-15);
        let (lo, hi) = axis_overlap(&a, &b);
        assert!((hi - lo - 0.07).abs() < 1e-15);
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
}
