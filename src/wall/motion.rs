//! Prescribed motion of a kinematic wall: phases of constant velocity and angular velocity,
//! each from a start time to an end time (a gate that opens, a drum that turns, a belt).
//!
//! The wall's body is a velocity-based kinematic rapier body; before each step the world sets
//! its velocities to [`WallMotion::step_velocity`], which rapier integrates about the body's
//! origin (a moving wall's collider has zero density, so its centre of mass is the body's
//! origin; the angular velocity turns the wall about that point). The contact laws read the
//! same velocities: the wall's velocity at the contact point, `v + ω × (p - origin)`, enters
//! the relative velocity of the normal dashpot and of friction
//! ([`crate::contact::Kinematics::velocity_at`]).
//!
//! **Phase edges inside a step.** A phase that starts or ends within a step `[t, t + dt]`
//! contributes its velocity times the fraction of the step it covers, so the wall's
//! displacement over every step, and so over the whole schedule, is exact (for a fixed
//! rotation axis; for several phases with different axes, to first order in `ω dt`).

use crate::error::DemError;
use rapier3d_f64::math::Vector;

/// One phase: constant velocities from `start` to `end` (s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionPhase {
    /// Velocity of the wall's origin (m/s).
    pub linvel: Vector,
    /// Angular velocity about the wall's origin (rad/s, world frame).
    pub angvel: Vector,
    /// Start time (s).
    pub start: f64,
    /// End time (s), > start; may be infinite.
    pub end: f64,
}

impl MotionPhase {
    /// A phase that lasts for ever from t = 0.
    pub fn constant(linvel: Vector, angvel: Vector) -> Self {
        MotionPhase {
            linvel,
            angvel,
            start: 0.0,
            end: f64::INFINITY,
        }
    }

    /// The part of `[t0, t1]` inside the phase (s, >= 0).
    fn overlap(&self, t0: f64, t1: f64) -> f64 {
        (t1.min(self.end) - t0.max(self.start)).max(0.0)
    }
}

/// A wall's schedule: phases that do not overlap in time, sorted by start. Between and
/// outside the phases the wall is at rest.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct WallMotion {
    phases: Vec<MotionPhase>,
}

impl WallMotion {
    /// The schedule, checked: finite velocities, finite starts, `end > start`, no overlap
    /// between phases (taken in the order given, which must be by start time). Errors name
    /// `what.phases[i]`.
    pub fn new(phases: Vec<MotionPhase>, what: &str) -> Result<Self, DemError> {
        for (i, p) in phases.iter().enumerate() {
            let field = format!("{what}[{i}]");
            if !p.linvel.is_finite() {
                return Err(DemError::invalid(
                    format!("{field}.velocity"),
                    format!("{:?}", p.linvel.to_array()),
                    "must be finite (m/s)",
                ));
            }
            if !p.angvel.is_finite() {
                return Err(DemError::invalid(
                    format!("{field}.angular_velocity"),
                    format!("{:?}", p.angvel.to_array()),
                    "must be finite (rad/s)",
                ));
            }
            if !p.start.is_finite() {
                return Err(DemError::invalid(
                    format!("{field}.start"),
                    p.start,
                    "must be a finite time in seconds",
                ));
            }
            // NaN fails too
            if p.end.is_nan() || p.end <= p.start {
                return Err(DemError::invalid(
                    format!("{field}.end"),
                    p.end,
                    &format!("must be after start = {} s", p.start),
                ));
            }
            if i > 0 && p.start < phases[i - 1].end {
                return Err(DemError::invalid(
                    format!("{field}.start"),
                    p.start,
                    &format!(
                        "phases must follow each other: {what}[{}] ends at {} s",
                        i - 1,
                        phases[i - 1].end
                    ),
                ));
            }
        }
        Ok(WallMotion { phases })
    }

    /// A single phase lasting for ever from t = 0 (a belt, a drum).
    pub fn constant(linvel: Vector, angvel: Vector) -> Self {
        WallMotion {
            phases: vec![MotionPhase::constant(linvel, angvel)],
        }
    }

    /// The phases.
    pub fn phases(&self) -> &[MotionPhase] {
        &self.phases
    }

    /// The velocities to hold over the step `[t, t + dt]` (m/s, rad/s): every phase's
    /// velocities times the fraction of the step it covers (see the module doc). With
    /// `dt = 0`, the velocities at `t` (a phase counts from its start, inclusive).
    pub fn step_velocity(&self, t: f64, dt: f64) -> (Vector, Vector) {
        if dt <= 0.0 {
            return self
                .phases
                .iter()
                .find(|p| p.start <= t && t < p.end)
                .map_or((Vector::ZERO, Vector::ZERO), |p| (p.linvel, p.angvel));
        }
        let (mut v, mut w) = (Vector::ZERO, Vector::ZERO);
        for p in &self.phases {
            let f = p.overlap(t, t + dt) / dt;
            if f > 0.0 {
                v += p.linvel * f;
                w += p.angvel * f;
            }
        }
        (v, w)
    }

    /// The displacement of the wall's origin from time 0 to `t` (m): the integral of the
    /// phases' velocities.
    pub fn displacement(&self, t: f64) -> Vector {
        self.phases
            .iter()
            .map(|p| p.linvel * p.overlap(0.0, t))
            .fold(Vector::ZERO, |a, b| a + b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gate() -> WallMotion {
        WallMotion::new(
            vec![MotionPhase {
                linvel: Vector::new(1.0, 0.0, 0.0),
                angvel: Vector::ZERO,
                start: 0.25,
                end: 0.75,
            }],
            "motion",
        )
        .unwrap()
    }

    #[test]
    fn a_phase_edge_inside_a_step_counts_its_fraction() {
        let m = gate();
        // steps of 0.1 s from 0: the phase covers half of [0.2, 0.3] and of [0.7, 0.8]
        let v: Vec<f64> = (0..10)
            .map(|k| m.step_velocity(0.1 * k as f64, 0.1).0.x)
            .collect();
        for (k, expected) in [0.0, 0.0, 0.5, 1.0, 1.0, 1.0, 1.0, 0.5, 0.0, 0.0]
            .iter()
            .enumerate()
        {
            assert!((v[k] - expected).abs() < 1e-12, "step {k}: {}", v[k]);
        }
        // the steps add up to the phase's displacement, 0.5 m
        let total: f64 = v.iter().map(|x| x * 0.1).sum();
        assert!((total - 0.5).abs() < 1e-12);
        assert!((m.displacement(10.0).x - 0.5).abs() < 1e-12);
        assert!((m.displacement(0.5).x - 0.25).abs() < 1e-12);
    }

    #[test]
    fn bad_schedules_name_the_phase() {
        let p = |start: f64, end: f64| MotionPhase {
            linvel: Vector::X,
            angvel: Vector::ZERO,
            start,
            end,
        };
        let e = WallMotion::new(vec![p(0.0, 1.0), p(0.5, 2.0)], "walls[2].motion").unwrap_err();
        assert!(
            e.to_string().starts_with("walls[2].motion[1].start = 0.5"),
            "{e}"
        );
        let e = WallMotion::new(vec![p(1.0, 1.0)], "m").unwrap_err();
        assert!(e.to_string().starts_with("m[0].end = 1"), "{e}");
        let mut bad = p(0.0, 1.0);
        bad.angvel = Vector::new(f64::NAN, 0.0, 0.0);
        let e = WallMotion::new(vec![bad], "m").unwrap_err();
        assert!(e.to_string().starts_with("m[0].angular_velocity"), "{e}");
    }
}
