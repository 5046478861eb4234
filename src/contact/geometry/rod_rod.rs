//! Two rods: which of the paper's rod-rod patterns touch (Fig 3) and, where they meet, how
//! their laws are blended.
//!
//! **The regimes.** The closest points of the two axis segments give the overlap δ, the
//! normal and the point pattern: cap on cap (eq 10), cap on cylinder (eq 11), crossed
//! cylinders (eq 14 at the crossing angle θ). Two cylinders whose Hertz ellipse (major axis
//! `2a = 2 sqrt(δ/2A)`, A the smaller relative curvature) is at least as long as their common
//! stretch `ℓ` are parallel (the stage-1 switch rule: an ellipse cannot be longer than the
//! cylinders it lies on); `ℓ` is measured along the bisector of the axes, so that rods
//! crossing near 90° (whose projections onto each other are short) stay crossed. In the
//! parallel regime the line law of eqs 12-13 acts on the penetration profile along the
//! stretch, but only where it holds: a loaded stretch shorter than a few contact half-widths
//! (see [`super::blend::line_validity`]; the half-width is at least `sqrt(2 R* δ)`, and at
//! least the strip of the fitted load range) is not a line, and carries the point law of a
//! short parallel overlap instead. That point law is eq 11: where two parallel cylinders
//! overlap over a vanishing stretch, each side of the contact is a cylinder on one body and a
//! cap on the other, which is exactly eq 11's pair of curvatures (1/r along, 2/r across); when
//! the stretch opens into an axial gap the caps alone touch, eq 10. Eq 14 is never used in the
//! parallel regime, where it grows without bound.
//!
//! **Weights.** With β the parallel weight (0 crossed, 1 parallel) and λ the line validity:
//! line law × βλ, short-parallel point law × β(1 - λ), crossed point law × (1 - β). With
//! [`Junctions::Paper`] β is a step at the switch and the crossed point law changes with the
//! closest point's part; with [`Junctions::Blended`] β rises smoothly from half the switch
//! ratio, and each rod's cap weight rises over the ellipse's semi-axis as the crossing nears
//! the rod's cylinder end, so eq 14 gives way to eq 11 (and eq 11 to eq 10) continuously.

use super::blend::{line_validity, Junctions};
use super::segment::{any_perpendicular, PARALLEL_SIN2};
use super::segment::{axis_overlap, closest_axis_parameters, line_profile_3, RodAxis};
use super::{Contact, LinePart, PointPart};
use crate::contact::pattern::ContactPattern;
use crate::contact::stiffness::{
    cap_cap_stiffness, cap_cylinder_stiffness, inclined_cylinder_stiffness, CrossedCurvatures,
};
use rapier3d_f64::math::Vector;

/// Tolerance (relative to the radius) within which a closest point counts as an axis end.
const END_TOLERANCE: f64 = 1e-9;

/// What the contact of two rods takes from their radii alone: the reduced radius, the point
/// laws' stiffness per modulus and the crossed cylinders' curvature terms. A listed pair's
/// radii do not change, so the pipeline keeps these per pair (a dozen divisions and four
/// square roots a contact, otherwise).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RodPairRadii {
    /// `R* = r1 r2 / (r1 + r2)` (m).
    pub reduced: f64,
    /// `k / E*` of eq 10, cap on cap (m^0.5).
    pub cap_cap: f64,
    /// `k / E*` of eq 11: A's cap on B's cylinder, then B's cap on A's (m^0.5).
    pub cap_on_cylinder: [f64; 2],
    /// The curvature terms of eq 14's ellipse.
    pub curvatures: CrossedCurvatures,
}

impl RodPairRadii {
    /// The terms of rod A (body 1) and rod B (body 2).
    pub fn of(a: &RodAxis, b: &RodAxis) -> RodPairRadii {
        RodPairRadii {
            reduced: a.radius * b.radius / (a.radius + b.radius),
            cap_cap: cap_cap_stiffness(a.radius, b.radius, 1.0),
            cap_on_cylinder: [
                cap_cylinder_stiffness(a.radius, b.radius, 1.0),
                cap_cylinder_stiffness(b.radius, a.radius, 1.0),
            ],
            curvatures: CrossedCurvatures::of(a.radius, b.radius),
        }
    }
}

/// The contact of rod A (body 1) on rod B (body 2), or `None` if they do not touch.
///
/// `line_half_width` (m) is the smallest half-width the line law may assume for this pair
/// (for the fitted law of eq 5, the strip at the top of its fitted load range, see
/// [`crate::contact::stiffness::line_fit_half_width`]); below a few of it no stretch is a line.
pub fn rod_rod_contact(
    a: &RodAxis,
    b: &RodAxis,
    junctions: Junctions,
    line_half_width: f64,
) -> Option<Contact> {
    rod_rod_contact_of_radii(a, b, &RodPairRadii::of(a, b), junctions, line_half_width)
}

/// [`rod_rod_contact`] with the pair's radius terms given (`radii`, of A and B in this order).
pub fn rod_rod_contact_of_radii(
    a: &RodAxis,
    b: &RodAxis,
    radii: &RodPairRadii,
    junctions: Junctions,
    line_half_width: f64,
) -> Option<Contact> {
    let closest = ClosestPoints::of(a, b);
    rod_rod_contact_at(a, b, &closest, radii, junctions, line_half_width)
}

/// The closest points of two rods' axis segments A and B.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosestPoints {
    /// A's axis parameter (m from its centre).
    pub s: f64,
    /// B's axis parameter (m).
    pub t: f64,
    /// B's point (m).
    pub on_b: Vector,
    /// From B's point to A's (m).
    pub gap: Vector,
    /// `|gap|` (m): the rods' surfaces are `distance - r_A - r_B` apart.
    pub distance: f64,
}

impl ClosestPoints {
    /// The closest points of `a` and `b` ([`closest_axis_parameters`]).
    pub fn of(a: &RodAxis, b: &RodAxis) -> Self {
        let (s, t) = closest_axis_parameters(a, b);
        let (on_a, on_b) = (a.point(s), b.point(t));
        let gap = on_a - on_b;
        ClosestPoints {
            s,
            t,
            on_b,
            gap,
            distance: gap.length(),
        }
    }
}

/// [`rod_rod_contact_of_radii`] with the axes' closest points given (`closest`, of A and B
/// in this order): the pipeline has them already when it looks at how far apart the rods are.
pub fn rod_rod_contact_at(
    a: &RodAxis,
    b: &RodAxis,
    closest: &ClosestPoints,
    radii: &RodPairRadii,
    junctions: Junctions,
    line_half_width: f64,
) -> Option<Contact> {
    debug_assert!(
        *radii == RodPairRadii::of(a, b),
        "the radius terms of another pair"
    );
    let ClosestPoints {
        s,
        t,
        on_b: pb,
        gap,
        distance,
    } = *closest;
    let overlap = a.radius + b.radius - distance;
    if overlap <= 0.0 {
        return None;
    }
    let normal = if distance > 0.0 {
        gap / distance
    } else {
        any_perpendicular(a.axis)
    };
    let point = pb + normal * (b.radius - 0.5 * overlap);
    let at_end_a = s.abs() >= a.half_length - END_TOLERANCE * a.radius;
    let at_end_b = t.abs() >= b.half_length - END_TOLERANCE * b.radius;
    let cos = a.axis.dot(b.axis);
    let reduced = radii.reduced;
    let g10 = radii.cap_cap;
    let [g11_a_on_b, g11_b_on_a] = radii.cap_on_cylinder;
    if a.half_length == 0.0 || b.half_length == 0.0 {
        // A sphere: only caps touch it. On a rod it meets the rod's cylinder (eq 11) or, past
        // the cylinder's end, its cap (eq 10).
        let patch = patch_of_cap(reduced, junctions.sizing_overlap(overlap, reduced));
        let cap_a = if a.half_length == 0.0 {
            1.0
        } else {
            junctions.cap_weight(room_on(a, b.center), patch, at_end_a)
        };
        let cap_b = if b.half_length == 0.0 {
            1.0
        } else {
            junctions.cap_weight(room_on(b, a.center), patch, at_end_b)
        };
        let mut weights = Weights::default();
        weights.add(ContactPattern::CapCap, cap_a * cap_b, g10);
        weights.add(
            ContactPattern::CapCylinder,
            cap_a * (1.0 - cap_b),
            g11_a_on_b,
        );
        weights.add(
            ContactPattern::CapCylinder,
            (1.0 - cap_a) * cap_b,
            g11_b_on_a,
        );
        return Some(point_contact(
            weights.dominant,
            normal,
            point,
            overlap,
            weights.stiffness / weights.total,
        ));
    }
    // Eq 14 holds while its ellipse, at the contact's overlap, fits on the common stretch
    // (validity); the junction blends size the patch at the reference overlap instead (see
    // `Junctions::Blended`), so that their weights do not change with the overlap.
    let sizing = junctions.sizing_overlap(overlap, reduced);
    let semi_axis = radii.curvatures.major_semi_axis_at_cos(cos, overlap);
    let patch = radii.curvatures.major_semi_axis_at_cos(cos, sizing);
    let bisector_stretch = bisector_overlap(a, b, cos);
    let ratio = if bisector_stretch > 0.0 {
        2.0 * semi_axis / bisector_stretch
    } else {
        f64::INFINITY
    };
    let parallel = junctions.parallel_weight(ratio);

    // The crossed regime: eq 14 blended onto the caps near each cylinder end.
    let mut crossed = Weights::default();
    if parallel < 1.0 {
        let (room_a, room_b) = crossing_room(a, b, cos);
        let w_a = junctions.cap_weight(room_a, patch, at_end_a);
        let w_b = junctions.cap_weight(room_b, patch, at_end_b);
        // the angle itself only here, for eq 14's table (the parallel regime needs none)
        let angle = cos.abs().min(1.0).acos();
        let g14 = inclined_cylinder_stiffness(a.radius, b.radius, 1.0, angle);
        let w = 1.0 - parallel;
        crossed.add(
            ContactPattern::InclinedCylinders,
            w * (1.0 - w_a) * (1.0 - w_b),
            g14,
        );
        crossed.add(
            ContactPattern::CapCylinder,
            w * w_a * (1.0 - w_b),
            g11_a_on_b,
        );
        crossed.add(
            ContactPattern::CapCylinder,
            w * (1.0 - w_a) * w_b,
            g11_b_on_a,
        );
        crossed.add(ContactPattern::CapCap, w * w_a * w_b, g10);
    }

    // The parallel regime: the line law where the loaded stretch is a line, else the point law
    // of a short parallel overlap (eq 11, giving way to eq 10 as an axial gap opens).
    let mut line = None;
    let mut line_normal = normal;
    let mut short = Weights::default();
    if parallel > 0.0 {
        let (lo, hi) = axis_overlap(a, b);
        let stretch = hi - lo;
        let mut validity = 0.0;
        if stretch > 0.0 {
            if let Some(part) = line_part(a, b, lo, hi, s, normal, reduced) {
                let peak = part.1;
                let half_width = (2.0 * reduced * peak).sqrt().max(line_half_width);
                validity = line_validity(part.0.profile.loaded_length, half_width);
                if validity > 0.0 {
                    line = Some(LinePart {
                        weight: parallel * validity,
                        ..part.0
                    });
                    line_normal = part.2;
                }
            }
        }
        let gap_weight = match junctions {
            Junctions::Paper => f64::from(u8::from(at_end_a && at_end_b)),
            Junctions::Blended => {
                super::blend::smoothstep(-stretch / (2.0 * patch_of_cap(reduced, sizing)))
            }
        };
        let w = parallel * (1.0 - validity);
        short.add(
            ContactPattern::CapCylinder,
            w * (1.0 - gap_weight),
            0.5 * (g11_a_on_b + g11_b_on_a),
        );
        short.add(ContactPattern::CapCap, w * gap_weight, g10);
    }

    let weights = crossed.merged(&short);
    let line_weight = line.map_or(0.0, |l| l.weight);
    // The contact's one normal: the line's where the line carries it all, blended with the
    // closest points' by the weights where point laws share the load (the two agree on
    // parallel axes and differ by the skew times the centroid's distance from the closest
    // points over the axes' separation).
    let closest_normal = normal;
    let normal = (normal * (1.0 - line_weight) + line_normal * line_weight).normalize();
    let pattern = if line_weight >= weights.largest_weight() {
        ContactPattern::ParallelCylinders
    } else {
        weights.dominant
    };
    let points = if weights.total > 0.0 {
        [
            Some(PointPart {
                point,
                overlap,
                stiffness_per_modulus: weights.stiffness / weights.total,
                weight: weights.total,
                normal: (line_weight > 0.0).then_some(closest_normal),
            }),
            None,
        ]
    } else {
        [None, None]
    };
    Some(Contact {
        pattern,
        normal,
        overlap,
        line,
        points,
    })
}

/// A contact that is one Hertz point.
fn point_contact(
    pattern: ContactPattern,
    normal: rapier3d_f64::math::Vector,
    point: rapier3d_f64::math::Vector,
    overlap: f64,
    stiffness_per_modulus: f64,
) -> Contact {
    Contact {
        pattern,
        normal,
        overlap,
        line: None,
        points: [
            Some(PointPart {
                point,
                overlap,
                stiffness_per_modulus,
                weight: 1.0,
                normal: None,
            }),
            None,
        ],
    }
}

/// Point laws accumulated with their weights: `Σ w k/E*`, `Σ w`, and the heaviest pattern.
#[derive(Clone, Copy, Debug)]
struct Weights {
    stiffness: f64,
    total: f64,
    dominant: ContactPattern,
    dominant_weight: f64,
}

impl Default for Weights {
    fn default() -> Self {
        Weights {
            stiffness: 0.0,
            total: 0.0,
            dominant: ContactPattern::CapCap,
            dominant_weight: 0.0,
        }
    }
}

impl Weights {
    fn add(&mut self, pattern: ContactPattern, weight: f64, stiffness_per_modulus: f64) {
        if weight <= 0.0 {
            return;
        }
        self.stiffness += weight * stiffness_per_modulus;
        self.total += weight;
        if weight > self.dominant_weight {
            self.dominant = pattern;
            self.dominant_weight = weight;
        }
    }

    fn merged(&self, other: &Weights) -> Weights {
        let mut out = *self;
        out.stiffness += other.stiffness;
        out.total += other.total;
        if other.dominant_weight > out.dominant_weight {
            out.dominant = other.dominant;
            out.dominant_weight = other.dominant_weight;
        }
        out
    }

    fn largest_weight(&self) -> f64 {
        self.dominant_weight
    }
}

/// The line part of two near-parallel rods over A's stretch `[lo, hi]`: the penetration
/// sampled at the stretch's ends and at the closest point `s` (piecewise linear between), and
/// the largest sampled depth.
fn line_part(
    a: &RodAxis,
    b: &RodAxis,
    lo: f64,
    hi: f64,
    s: f64,
    normal: rapier3d_f64::math::Vector,
    reduced: f64,
) -> Option<(LinePart, f64, rapier3d_f64::math::Vector)> {
    let reach = a.radius + b.radius;
    let depth = |x: f64| {
        let p = a.point(x);
        let t = (p - b.center)
            .dot(b.axis)
            .clamp(-b.half_length, b.half_length);
        reach - (p - b.point(t)).length()
    };
    let mid = s.clamp(lo, hi);
    let samples = [(lo, depth(lo)), (mid, depth(mid)), (hi, depth(hi))];
    let profile = line_profile_3(samples[0], samples[1], samples[2])?;
    let peak = samples.iter().fold(0.0f64, |m, x| m.max(x.1));
    // The line acts along the separation of the two axes, not along the closest points'
    // normal: on skewed axes the two differ away from the closest points, and a force along
    // the closest points' normal applied along the stretch has a moment about B's axis, which
    // no frictionless force on a smooth cylinder has (it spins a rod up about its own axis).
    // The line's centre and each Gauss point lie midway through the overlap on the line that
    // joins the two axes at their station, and act along it.
    let mean = profile.integral / profile.loaded_length;
    let across = |x: f64| {
        let on_a = a.point(x);
        let t = (on_a - b.center)
            .dot(b.axis)
            .clamp(-b.half_length, b.half_length);
        let separation = on_a - b.point(t);
        let n = if separation.length() > 0.0 {
            separation.normalize()
        } else {
            normal
        };
        (on_a - n * (a.radius - 0.5 * mean), n)
    };
    let centroid = lo + profile.centroid;
    let (center, line_normal) = across(centroid);
    let gauss = profile.loaded_length / (2.0 * 3f64.sqrt());
    let spots = Some([across(centroid - gauss), across(centroid + gauss)]);
    Some((
        LinePart {
            center,
            direction: a.axis,
            stiffness_length: hi - lo,
            effective_radius: reduced,
            profile,
            spring: super::LineSpring::Unknown,
            weight: 1.0,
            spots,
        },
        peak,
        line_normal,
    ))
}

/// Length (m) of the common stretch of the two rods' cylinders measured along the bisector of
/// their axes (negative: an axial gap). For near-parallel rods it is the common stretch of
/// eqs 12-13; for rods crossing near 90°, whose projections onto each other shrink to a
/// point, it stays of the order of the rods' length.
fn bisector_overlap(a: &RodAxis, b: &RodAxis, cos: f64) -> f64 {
    let aligned_b = if cos >= 0.0 { b.axis } else { -b.axis };
    let sum = a.axis + aligned_b;
    let u = if sum.length_squared() > 0.0 {
        sum.normalize()
    } else {
        a.axis
    };
    let (ca, cb) = (a.center.dot(u), b.center.dot(u));
    let (ea, eb) = (
        a.half_length * a.axis.dot(u).abs(),
        b.half_length * b.axis.dot(u).abs(),
    );
    (ca + ea).min(cb + eb) - (ca - ea).max(cb - eb)
}

/// Signed distances (m) from the crossing of the two axis lines to each rod's nearer
/// cylinder end, measured along that rod (negative: the crossing is beyond the end, on the
/// cap). For parallel axes, half the common stretch on both.
fn crossing_room(a: &RodAxis, b: &RodAxis, cos: f64) -> (f64, f64) {
    let r = a.center - b.center;
    let denom = 1.0 - cos * cos;
    if denom <= PARALLEL_SIN2 {
        let (lo, hi) = axis_overlap(a, b);
        let half = 0.5 * (hi - lo);
        return (half, half);
    }
    let (d, e) = (a.axis.dot(r), b.axis.dot(r));
    let s = (cos * e - d) / denom;
    let t = (e - cos * d) / denom;
    (a.half_length - s.abs(), b.half_length - t.abs())
}

/// Signed distance (m) from the projection of `p` onto the rod's axis to the rod's nearer
/// cylinder end (negative beyond the end): where a sphere centred at `p` touches the rod.
fn room_on(rod: &RodAxis, p: rapier3d_f64::math::Vector) -> f64 {
    rod.half_length - (p - rod.center).dot(rod.axis).abs()
}

/// The radius (m) of a Hertz cap patch at overlap `overlap`, `sqrt(R* δ)`.
fn patch_of_cap(reduced: f64, overlap: f64) -> f64 {
    (reduced * overlap).sqrt()
}
