//! The DEM time step from the stiffest contact of a scene.
//!
//! An explicit step resolves a contact only if it takes many steps through it. For every pair
//! of rod kinds (and rod kind and wall material) that can touch, and every pattern between
//! them, the contact duration is computed from the law's stiffness and the smallest effective
//! mass the contact point can present; the step is a fixed fraction of the shortest:
//!
//! - linear laws (eqs 5-6): the undamped half period `π sqrt(m*/k)` (damping only lengthens it);
//! - Hertz laws (eq 8): `3.2181 (m*² / (k² v))^(1/5)`, the duration of an undamped Hertz impact
//!   at approach speed `v` (Johnson §11.4: `2.87 (m*² / (R* E*² v))^(1/5)` when
//!   `k = 4/3 E* sqrt(R*)`), at the scene's reference impact speed;
//! - with the Mindlin tangential spring, the tangential half period `π sqrt(m_t/k_t)`, `k_t`
//!   the tangential stiffness at the peak overlap of that impact; with rolling resistance, the
//!   rolling spring's `π sqrt(I/k_r)`.
//!
//! **Effective mass.** The contact point of a rod can present much less than the rod's mass:
//! struck at an end across its axis, `1/m = 1/M + (L/2)²/I_x`, a quarter of M for a long rod.
//! The lever of the normal force about the centre is at most L/2 (the normal passes through
//! the axis at a cylinder and through the cap's centre at a cap), so the Hertz patterns take
//! `1/m_i = 1/M_i + (L_i/2)²/I_x,i` for each free body, summed over the two bodies: every
//! point impact, central or not, then has at least the step's number of steps. A line contact
//! is stiffest when it is longest, and then it is centred (its stiffness grows with its length
//! ℓ; end-aligned, its lever is (L - ℓ)/2): its duration `π sqrt(m(ℓ)/k(ℓ))` is shortest at
//! ℓ = L, where `m/k ∝ 1/((1 + 3 (1 - x)²) x)` (x = ℓ/L, I_x ≈ M L²/12) has its minimum, so the
//! line patterns take the translational masses. Tangentially the contact point also turns the
//! rod about its axis: `1/m_t,i = 1/M_i + r²/I_z,i + (L_i/2)²/I_x,i`.
//!
//! The inclined law is listed at 15°; it is used only above the parallel switch angle
//! (see [`crate::contact::geometry::rod_rod`]), where its force is at most the line law's.

use crate::contact::geometry::{rod_rod_contact, RodAxis};
use crate::contact::stiffness::{
    cap_cap_stiffness, cap_cylinder_stiffness, cap_wall_stiffness, inclined_cylinder_stiffness,
    line_fit_half_width, line_stiffness, DEFAULT_MAX_LINE_LOAD,
};
use crate::contact::{ContactPattern, Junctions, LineLaw, PairConstants, TangentialModel};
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

/// One kind of body in a contact: its shape, mass and inertia (infinite mass: immovable).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyKind {
    /// The rod's shape.
    pub shape: RodShape,
    /// Mass (kg), infinite for a fixed rod.
    pub mass: f64,
    /// Principal moments `(I_x = I_y, I_z)` (kg m²).
    pub inertia: (f64, f64),
}

impl BodyKind {
    /// A rod of `shape` and density `density`; `fixed` makes it immovable.
    pub fn rod(shape: RodShape, density: f64, fixed: bool) -> Self {
        BodyKind {
            shape,
            mass: if fixed {
                f64::INFINITY
            } else {
                shape.mass(density)
            },
            inertia: shape.principal_inertia(density),
        }
    }

    /// `1/M`, 0 if immovable: the inverse mass a centred line contact presents.
    pub fn inv_mass(&self) -> f64 {
        if self.mass.is_finite() {
            1.0 / self.mass
        } else {
            0.0
        }
    }

    /// `1/m` of the contact point along the normal, at its worst (a tip struck across the
    /// axis): `1/M + (L/2)²/I_x`; 0 if immovable.
    pub fn inv_normal_mass(&self) -> f64 {
        if !self.mass.is_finite() {
            return 0.0;
        }
        let h = 0.5 * self.shape.length;
        1.0 / self.mass + h * h / self.inertia.0
    }

    /// `1/m` of the contact point tangentially, at its worst: `1/M + r²/I_z + (L/2)²/I_x`.
    pub fn inv_tangential_mass(&self) -> f64 {
        if !self.mass.is_finite() {
            return 0.0;
        }
        let (h, r) = (0.5 * self.shape.length, self.shape.radius);
        1.0 / self.mass + r * r / self.inertia.1 + h * h / self.inertia.0
    }
}

/// One pattern's law between two kinds of body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PatternLaw {
    /// The pattern.
    pub pattern: ContactPattern,
    /// Stiffness: N/m (linear) or N/m^1.5 (Hertz).
    pub k: f64,
    /// Smallest effective mass of the contact point along the normal (kg).
    pub mass: f64,
    /// Damping: `c` (N s/m) of eq 6 for linear laws at that mass, α of eq 8 for Hertz.
    pub damping: f64,
    /// Normal contact duration (s), see the module doc.
    pub contact_time: f64,
    /// Tangential half period (s) with the Mindlin spring, `None` under eq 7.
    pub tangential_time: Option<f64>,
    /// Rolling spring half period (s), if the pair has rolling resistance.
    pub rolling_time: Option<f64>,
    /// For inclined cylinders: eq 14's k at 90°, 60°, 45°, 30° and 15°, and the switch angle.
    pub inclined: Option<InclinedDetail>,
}

impl PatternLaw {
    /// The shortest of its durations (s).
    pub fn shortest_time(&self) -> f64 {
        self.contact_time
            .min(self.tangential_time.unwrap_or(f64::INFINITY))
            .min(self.rolling_time.unwrap_or(f64::INFINITY))
    }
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
/// centres, overlapping by `overlap` (m), are mainly in the parallel pattern: the switch rule
/// of [`crate::contact::geometry::rod_rod`] applied to that geometry, found by bisection.
pub fn parallel_switch_angle(
    a: RodShape,
    b: RodShape,
    junctions: Junctions,
    line_half_width: f64,
    overlap: f64,
) -> f64 {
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
        rod_rod_contact(&axis_a, &axis_b, junctions, line_half_width)
            .is_some_and(|c| c.pattern == ContactPattern::ParallelCylinders)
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

/// The laws of one pair of body kinds and how to time them.
#[derive(Clone, Copy, Debug)]
pub struct PairTiming<'a> {
    /// The pair's constants.
    pub constants: &'a PairConstants,
    /// The line law.
    pub line_law: LineLaw,
    /// The junction mode (for the switch angle).
    pub junctions: Junctions,
    /// Reference impact speed (m/s).
    pub impact_speed: f64,
}

/// Stiffness and durations of each pattern between a rod and a wall (`other = None`) or a rod.
pub fn pattern_laws(
    rod: BodyKind,
    other: Option<BodyKind>,
    timing: &PairTiming,
) -> Vec<PatternLaw> {
    let constants = timing.constants;
    let max_line_load = match timing.line_law {
        LineLaw::Fitted { max_line_load } => max_line_load,
        LineLaw::Exact => DEFAULT_MAX_LINE_LOAD,
    };
    let es = constants.e_star;
    let r = rod.shape.radius;
    let inv_m = rod.inv_normal_mass() + other.map_or(0.0, |o| o.inv_normal_mass());
    let inv_mt = rod.inv_tangential_mass() + other.map_or(0.0, |o| o.inv_tangential_mass());
    let m = 1.0 / inv_m;
    let m_line = 1.0 / (rod.inv_mass() + other.map_or(0.0, |o| o.inv_mass()));
    let mt = 1.0 / inv_mt;
    let axial_inertia = {
        let inv = 1.0 / rod.inertia.1
            + other.map_or(0.0, |o| {
                if o.mass.is_finite() {
                    1.0 / o.inertia.1
                } else {
                    0.0
                }
            });
        1.0 / inv
    };
    let rolling_radius = other.map_or(r, |o| r * o.shape.radius / (r + o.shape.radius));
    let mindlin = constants.tangential == TangentialModel::Mindlin;
    // tangential and rolling half periods for a normal tangent stiffness k_n (N/m)
    let slower = |k_n: f64| {
        let tangential = mindlin.then(|| PI * (mt / (constants.shear_ratio * k_n)).sqrt());
        let rolling = (constants.rolling_friction > 0.0).then(|| {
            let k_r = 2.25 * k_n * (constants.rolling_friction * rolling_radius).powi(2);
            PI * (axial_inertia / k_r).sqrt()
        });
        (tangential, rolling)
    };
    let linear = |pattern, k: f64| {
        let (tangential_time, rolling_time) = slower(k);
        let m = m_line;
        PatternLaw {
            pattern,
            k,
            mass: m,
            damping: 2.0 * constants.damping_ratio * (m * k).sqrt(),
            contact_time: PI * (m / k).sqrt(),
            tangential_time,
            rolling_time,
            inclined: None,
        }
    };
    let v = timing.impact_speed;
    let hertz = |pattern, k: f64| {
        // peak overlap of the undamped reference impact, and the tangent stiffness there
        let peak = (1.25 * m * v * v / k).powf(0.4);
        let (tangential_time, rolling_time) = slower(1.5 * k * peak.sqrt());
        PatternLaw {
            pattern,
            k,
            mass: m,
            damping: constants.alpha,
            contact_time: HERTZ_DURATION * (m * m / (k * k * v)).powf(0.2),
            tangential_time,
            rolling_time,
            inclined: None,
        }
    };
    let mut laws = Vec::new();
    match other {
        None => {
            if rod.shape.length > 0.0 {
                laws.push(linear(
                    ContactPattern::CylinderWall,
                    line_stiffness(rod.shape.length, r, es, max_line_load),
                ));
            }
            laws.push(hertz(ContactPattern::CapWall, cap_wall_stiffness(r, es)));
        }
        Some(o) => {
            let (shape, shape2) = (rod.shape, o.shape);
            let r2 = shape2.radius;
            laws.push(hertz(ContactPattern::CapCap, cap_cap_stiffness(r, r2, es)));
            if shape.length > 0.0 || shape2.length > 0.0 {
                laws.push(hertz(
                    ContactPattern::CapCylinder,
                    cap_cylinder_stiffness(r, r2, es).max(cap_cylinder_stiffness(r2, r, es)),
                ));
            }
            if shape.length > 0.0 && shape2.length > 0.0 {
                let overlap = shape.length.min(shape2.length);
                let reduced = r * r2 / (r + r2);
                let k_line = line_stiffness(overlap, reduced, es, max_line_load);
                laws.push(linear(ContactPattern::ParallelCylinders, k_line));
                let k14 = |t: f64| inclined_cylinder_stiffness(r, r2, es, t);
                let mut inclined =
                    hertz(ContactPattern::InclinedCylinders, k14(15f64.to_radians()));
                let weight = if rod.mass.is_finite() {
                    rod.mass
                } else {
                    o.mass
                };
                let weight_overlap = weight * STANDARD_GRAVITY / k_line;
                inclined.inclined = Some(InclinedDetail {
                    k_at_deg: [90.0, 60.0, 45.0, 30.0, 15.0].map(|d: f64| (d, k14(d.to_radians()))),
                    switch_angle_deg: parallel_switch_angle(
                        shape,
                        shape2,
                        timing.junctions,
                        line_fit_half_width(reduced, es, timing.line_law),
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
