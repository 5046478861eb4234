//! Rolling resistance about a rod's own axis: the elastic-plastic spring-dashpot model of
//! Ai, Chen, Rotter & Ooi (2011, Powder Technol. 206:269-282, their model C).
//!
//! A rod rolls about its axis; rolling resistance opposes that relative rotation with a
//! torque about the axis, projected into the contact's tangent plane (a rod spinning
//! end-on about its axis on its cap is twisting, not rolling, and meets none). With `ω_r` the
//! relative angular velocity of body 1 about the rolling axis `u`:
//!
//! - spring: `M_k -= k_r ω_r Δt`, `k_r = 2.25 k_n μ_r² R_r²` (Ai et al. eq 15, from Iwashita &
//!   Oda), `k_n` the normal contact's tangent stiffness, capped at `M_max = μ_r R_r F_n`;
//! - dashpot: `M_d = -η_r ω_r` with `η_r = 2 η* sqrt(I_r k_r)` while the spring is below the
//!   cap, none at the cap (their f = 0), `I_r` the rotational effective inertia about `u`.
//!
//! **Lever arm.** `R_r` is the rolling radius of the contact: the rod's radius on a wall and
//! `r1 r2 / (r1 + r2)` between two rods (Ai et al.'s effective radius), never the distance
//! from the centre to the contact point, which reaches L/2 + r at a cap and would make a rod
//! standing on its cap resist its own tumbling as a lever of its whole length.

use rapier3d_f64::math::Vector;

/// Default dashpot ratio η* of the rolling spring (Ai et al. recommend 0.3).
pub const DEFAULT_ROLLING_DAMPING: f64 = 0.3;

/// The rolling geometry of one contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RollingAxis {
    /// Unit rolling axis, in the tangent plane.
    pub axis: Vector,
    /// Rolling radius `R_r` (m).
    pub radius: f64,
}

impl RollingAxis {
    /// The rolling axis of a rod with unit axis `rod_axis` (and of another rod with axis
    /// `other_axis`, if it touches one) at a contact of unit normal `normal` and rolling
    /// radius `radius`: the mean of the axes (oriented alike) projected into the tangent
    /// plane; `None` if that has no length (a rod end-on).
    pub fn of(
        rod_axis: Vector,
        other_axis: Option<Vector>,
        normal: Vector,
        radius: f64,
    ) -> Option<Self> {
        let mean = match other_axis {
            Some(b) if b.dot(rod_axis) >= 0.0 => rod_axis + b,
            Some(b) => rod_axis - b,
            None => rod_axis,
        };
        let tangential = mean - normal * mean.dot(normal);
        let length = tangential.length();
        (length > 1e-6 * mean.length()).then(|| RollingAxis {
            axis: tangential / length,
            radius,
        })
    }
}

/// What the rolling law needs of one contact in one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Roll {
    /// The rolling axis.
    pub axis: RollingAxis,
    /// Relative angular velocity of body 1 about the axis (rad/s), at the velocities' time.
    pub rate: f64,
    /// The same at the positions' time, for the dashpot.
    pub rate_now: f64,
    /// Rotational effective inertia about the axis (kg m²).
    pub inertia: f64,
    /// Tangent stiffness of the normal contact (N/m).
    pub normal_stiffness: f64,
    /// Normal force (N).
    pub normal_force: f64,
    /// Rolling friction coefficient μ_r.
    pub friction: f64,
    /// Dashpot ratio η*.
    pub damping_ratio: f64,
    /// Time step (s).
    pub dt: f64,
}

/// The rolling torque on body 1 (N m) and the energy left in the rolling spring (J); updates
/// `spring`, the elastic torque on body 1.
pub fn rolling_resistance(roll: &Roll, spring: &mut Vector) -> (Vector, f64) {
    let r = roll.axis.radius;
    let k = 2.25 * roll.normal_stiffness * roll.friction * roll.friction * r * r;
    if roll.friction <= 0.0 || roll.normal_force <= 0.0 || k <= 0.0 {
        *spring = Vector::ZERO;
        return (Vector::ZERO, 0.0);
    }
    let u = roll.axis.axis;
    // the stored torque turned onto the current axis, keeping its size (the axis turns with
    // the rods)
    let signed = if spring.dot(u) >= 0.0 { 1.0 } else { -1.0 } * spring.length();
    let mut elastic = signed - k * roll.rate * roll.dt;
    let limit = roll.friction * r * roll.normal_force;
    let torque = if elastic.abs() >= limit {
        elastic = limit.copysign(elastic);
        elastic
    } else {
        let eta = 2.0 * roll.damping_ratio * (roll.inertia * k).sqrt();
        elastic - eta * roll.rate_now
    };
    *spring = u * elastic;
    (u * torque, 0.5 * elastic * elastic / k)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn roll(rate: f64) -> Roll {
        Roll {
            axis: RollingAxis {
                axis: Vector::X,
                radius: 1e-3,
            },
            rate,
            rate_now: rate,
            inertia: 1e-8,
            normal_stiffness: 1e6,
            normal_force: 1.0,
            friction: 0.1,
            damping_ratio: 0.0,
            dt: 1e-6,
        }
    }

    /// Ai et al.: the torque grows as k_r θ until it reaches μ_r R_r F_n.
    #[test]
    fn spring_then_plastic_limit() {
        let mut spring = Vector::ZERO;
        let k = 2.25 * 1e6 * 0.01 * 1e-6;
        let (m, _) = rolling_resistance(&roll(1.0), &mut spring);
        assert!((m.x + k * 1e-6).abs() < 1e-18);
        for _ in 0..100_000 {
            rolling_resistance(&roll(1.0), &mut spring);
        }
        let (m, _) = rolling_resistance(&roll(1.0), &mut spring);
        assert!((m.x + 0.1 * 1e-3 * 1.0).abs() < 1e-15);
    }

    #[test]
    fn the_axis_of_a_rod_end_on_is_none() {
        assert!(RollingAxis::of(Vector::Z, None, Vector::Z, 1e-3).is_none());
        let a = RollingAxis::of(Vector::X, Some(-Vector::X), Vector::Z, 1e-3).unwrap();
        assert!((a.axis - Vector::X).length() < 1e-15);
    }
}
