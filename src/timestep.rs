//! The DEM time step from the stiffest contact of a scene.
//!
//! An explicit step resolves a contact only if it takes many steps through it. For every pair
//! of rod kinds (and rod kind and wall material) that can touch, and every pattern between
//! them, the contact duration is computed from the law's stiffness and the effective mass;
//! the step is a fixed fraction of the shortest:
//!
//! - linear laws (eqs 5-6): the undamped half period `π sqrt(m*/k)` (damping only lengthens it);
//! - Hertz laws (eq 8): `3.2181 (m*² / (k² v))^(1/5)`, the duration of an undamped Hertz impact at
//!   approach speed `v` (Johnson §11.4: `2.87 (m*² / (R* E*² v))^(1/5)` when `k = 4/3 E* sqrt(R*)`),
//!   at the scene's reference impact speed.
//!
//! The inclined law is listed at 15°; it is used only above the parallel switch angle
//! (see [`crate::contact::law::rod_rod_forces`]), where its force is 0.67-0.93 of the line
//! law's (`tests/switches.rs`), so its local stiffness `1.5 F/δ` is at most 1.4 times the
//! line law's, which the fraction covers.

use crate::contact::geometry::RodAxis;
use crate::contact::law::rod_rod_forces;
use crate::contact::stiffness::{
    cap_cap_stiffness, cap_cylinder_stiffness, cap_wall_stiffness, inclined_cylinder_stiffness,
    line_stiffness, DEFAULT_MAX_LINE_LOAD,
};
use crate::contact::{ContactPattern, Kinematics, LawSettings, LineLaw, PairConstants};
use crate::rod::RodShape;
use rapier3d_f64::math::Vector;
use std::f64::consts::PI;

/// Dimensionless duration of the undamped Hertz impact `x'' = -x^1.5`, `x'(0) = 1`.
pub const HERTZ_DURATION: f64 = 3.2181;

/// Default fraction of the shortest contact duration taken as the step: 1/30, for which a
/// linear or Hertz impact rebounds within about 1% of its e (measured in
/// `tests/impacts.rs`).
pub const DEFAULT_STEP_FRACTION: f64 = 1.0 / 30.0;

/// A step longer than this fraction of the shortest contact is refused: fewer than five steps
/// per contact no longer resolves the rebound (symplectic Euler on a linear spring is unstable
/// beyond `2/π` of the half period; a step of 1/5 leaves a margin for damping and the Hertz
/// stiffening).
pub const MAX_STEP_FRACTION: f64 = 0.2;

/// Reference impact speed (m/s) for the Hertz durations unless the scene says otherwise.
pub const DEFAULT_IMPACT_SPEED: f64 = 1.0;

/// Standard gravity (m/s²), for the reference overlap of the switch angle.
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// One pattern's law between two kinds of body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PatternLaw {
    /// The pattern.
    pub pattern: ContactPattern,
    /// Stiffness: N/m (linear) or N/m^1.5 (Hertz).
    pub k: f64,
    /// Effective mass (kg).
    pub mass: f64,
    /// Damping: `c` (N s/m) of eq 6 for linear laws, α of eq 8 for Hertz.
    pub damping: f64,
    /// Contact duration (s), see the module doc.
    pub contact_time: f64,
    /// For inclined cylinders: eq 14's k at 90°, 60°, 45°, 30° and 15°, and the switch angle.
    pub inclined: Option<InclinedDetail>,
}

/// Eq 14 over angle, and where the parallel law takes over.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InclinedDetail {
    /// `(angle in degrees, k in N/m^1.5)` at 90, 60, 45, 30, 15 degrees.
    pub k_at_deg: [(f64, f64); 5],
    /// The crossing angle (degrees) below which two rods crossing at their centres are in
    /// the parallel pattern ([`parallel_switch_angle`]), at the overlap of one rod's weight
    /// resting on the other along its length (`δ = m g / k_line`, [`InclinedDetail::switch_overlap`]).
    /// It grows with the overlap, about as `sqrt(4 r δ) / (L/2)`.
    pub switch_angle_deg: f64,
    /// The overlap (m) at which `switch_angle_deg` is evaluated.
    pub switch_overlap: f64,
}

/// The crossing angle (rad) below which two rods of shapes `a` and `b` that cross at their
/// centres, overlapping by `overlap` (m), are in the parallel pattern: the switch rule of
/// [`crate::contact::law::rod_rod_forces`] applied to that geometry, found by bisection.
pub fn parallel_switch_angle(
    a: RodShape,
    b: RodShape,
    constants: &PairConstants,
    line_law: LineLaw,
    overlap: f64,
) -> f64 {
    let rest = Kinematics {
        inv_mass: 1.0,
        ..Kinematics::immovable(Vector::ZERO)
    };
    let settings = LawSettings { line_law, dt: 1.0 };
    let still = PairConstants {
        damping_ratio: 0.0,
        alpha: 0.0,
        friction: 0.0,
        ..*constants
    };
    let axis_a = RodAxis {
        center: Vector::ZERO,
        axis: Vector::X,
        half_length: 0.5 * a.length,
        radius: a.radius,
    };
    let is_parallel = |angle: f64| {
        let axis_b = RodAxis {
            center: Vector::new(0.0, 0.0, a.radius + b.radius - overlap),
            axis: Vector::new(angle.cos(), angle.sin(), 0.0),
            half_length: 0.5 * b.length,
            radius: b.radius,
        };
        rod_rod_forces(&axis_a, &rest, &axis_b, &rest, &still, &settings)
            .is_some_and(|f| f.pattern == ContactPattern::ParallelCylinders)
    };
    let (mut lo, mut hi) = (0.0, 0.5 * PI);
    if !is_parallel(lo) {
        return 0.0;
    }
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if is_parallel(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Stiffness and duration of each pattern between a rod and a wall (`other = None`) or a rod.
pub fn pattern_laws(
    rod: (RodShape, f64),
    other: Option<(RodShape, f64)>,
    constants: &PairConstants,
    line_law: LineLaw,
    impact_speed: f64,
) -> Vec<PatternLaw> {
    let max_line_load = match line_law {
        LineLaw::Fitted { max_line_load } => max_line_load,
        LineLaw::Exact => DEFAULT_MAX_LINE_LOAD,
    };
    let (shape, m1) = rod;
    let es = constants.e_star;
    let r = shape.radius;
    let linear = |pattern, k: f64, m: f64| PatternLaw {
        pattern,
        k,
        mass: m,
        damping: 2.0 * constants.damping_ratio * (m * k).sqrt(),
        contact_time: PI * (m / k).sqrt(),
        inclined: None,
    };
    let hertz = |pattern, k: f64, m: f64| PatternLaw {
        pattern,
        k,
        mass: m,
        damping: constants.alpha,
        contact_time: HERTZ_DURATION * (m * m / (k * k * impact_speed)).powf(0.2),
        inclined: None,
    };
    let mut laws = Vec::new();
    match other {
        None => {
            if shape.length > 0.0 {
                laws.push(linear(
                    ContactPattern::CylinderWall,
                    line_stiffness(shape.length, r, es, max_line_load),
                    m1,
                ));
            }
            laws.push(hertz(
                ContactPattern::CapWall,
                cap_wall_stiffness(r, es),
                m1,
            ));
        }
        Some((shape2, m2)) => {
            let m = if m2.is_finite() {
                m1 * m2 / (m1 + m2)
            } else {
                m1
            };
            let r2 = shape2.radius;
            laws.push(hertz(
                ContactPattern::CapCap,
                cap_cap_stiffness(r, r2, es),
                m,
            ));
            if shape.length > 0.0 || shape2.length > 0.0 {
                laws.push(hertz(
                    ContactPattern::CapCylinder,
                    cap_cylinder_stiffness(r, r2, es).max(cap_cylinder_stiffness(r2, r, es)),
                    m,
                ));
            }
            if shape.length > 0.0 && shape2.length > 0.0 {
                let overlap = shape.length.min(shape2.length);
                let k_line = line_stiffness(overlap, r * r2 / (r + r2), es, max_line_load);
                laws.push(linear(ContactPattern::ParallelCylinders, k_line, m));
                let k14 = |t: f64| inclined_cylinder_stiffness(r, r2, es, t);
                let mut inclined = hertz(
                    ContactPattern::InclinedCylinders,
                    k14(15f64.to_radians()),
                    m,
                );
                let weight_overlap = m1 * STANDARD_GRAVITY / k_line;
                inclined.inclined = Some(InclinedDetail {
                    k_at_deg: [90.0, 60.0, 45.0, 30.0, 15.0].map(|d: f64| (d, k14(d.to_radians()))),
                    switch_angle_deg: parallel_switch_angle(
                        shape,
                        shape2,
                        constants,
                        line_law,
                        weight_overlap,
                    )
                    .to_degrees(),
                    switch_overlap: weight_overlap,
                });
                laws.push(inclined);
            }
        }
    }
    laws
}
