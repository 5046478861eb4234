//! The tangential force of a contact: the paper's Coulomb law (eq 7) or a Mindlin-type
//! tangential spring with history, capped by Coulomb.
//!
//! **Mindlin** (Mindlin 1949; Mindlin & Deresiewicz 1953, in the incremental "no-slip"
//! form of DEM codes: LIGGGHTS `tangential_model_history.h`, DEM-Engine's Hertz-Mindlin,
//! LAMMPS `mindlin_force`, Thornton et al. 2013 eq 18). The spring force is kept as a force
//! `F_s` on body 1; each step it is turned into the current tangent plane keeping its length,
//! then loaded by the material slip of the last step, `F_s -= k_t v_t Δt`, where `v_t` is the
//! relative velocity of the two bodies' material points at the contact point (a rod rolling
//! about its own axis has none there, so it does not load the spring). The applied force
//! adds a tangential dashpot, `F_t = F_s - γ_t v_t`, and is capped by Coulomb: if
//! `|F_t| > μ F_n`, `F_t` is scaled to `μ F_n` and `F_s` reset to the elastic part of the
//! capped force (`F_s = F_t + γ_t v_t`), as LAMMPS does.
//!
//! - **Stiffness.** Hertz contacts: `k_t = 8 G* a` with `a` the contact radius (Mindlin), which
//!   is `(4 G*/E*)` times the normal contact's tangent stiffness `dF_n/dδ = 2 E* a`; the same
//!   ratio is applied to eqs 10, 11 and 14, whose patches are not circles. Line contacts
//!   (eqs 5, 12-13): `k_t = (4 G*/E*) k`, the Mindlin ratio of tangential to normal
//!   stiffness (`2(1-ν)/(2-ν)` = 0.79 for one material at ν = 0.35) applied to the line
//!   law's spring. Two-dimensional elasticity gives no finite tangential stiffness of a
//!   strip in isolation (its compliance grows with the log of the distance, as the normal
//!   one of eq 4 does), and the fitted line k already carries that log; taking the same
//!   ratio keeps the tangential oscillation of a line contact as fast as Mindlin's for a
//!   point, which is what the time step covers.
//! - **Damping.** `γ_t = 2 ζ sqrt(m_t k_t)` with ζ eq 6's damping ratio for the pair's
//!   restitution and `m_t` the tangential effective mass at the contact point (Tsuji et al.
//!   1992 take the tangential dashpot equal to the normal one).
//!
//! **Coulomb** (eq 7): `F_t = -μ F_n v_t/|v_t|` while that cannot stop the slip within one
//! step, else exactly the force that does (`m_t |v_t| / Δt`): no spring, no history.

use super::friction::coulomb_friction;
use super::state::rotate_into_plane;
use rapier3d_f64::math::Vector;

/// Which tangential law a pair of materials uses.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum TangentialModel {
    /// The paper's eq 7: Coulomb against the slip velocity, with the one-step stick limit.
    Coulomb,
    /// A Mindlin tangential spring with history, capped by Coulomb (see the module doc).
    #[default]
    Mindlin,
}

/// What the tangential law needs of one contact in one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slip {
    /// Unit contact normal.
    pub normal: Vector,
    /// Tangential material velocity of body 1 relative to body 2 at the contact point, at
    /// the velocities' time (m/s): the slip of the last step.
    pub velocity: Vector,
    /// The same at the positions' time (m/s), for the dashpot.
    pub velocity_now: Vector,
    /// Tangential effective mass at the contact point (kg).
    pub mass: f64,
    /// Normal force (N, >= 0).
    pub normal_force: f64,
    /// Coulomb coefficient μ.
    pub friction: f64,
    /// Time step (s).
    pub dt: f64,
}

/// The tangential force on body 1 and the energy left in its spring.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TangentialForce {
    /// Force on body 1 (N).
    pub force: Vector,
    /// Elastic energy left in the spring (J).
    pub stored_energy: f64,
}

/// Eq 7 with the stick limit (see [`coulomb_friction`]).
pub fn coulomb_tangential(slip: &Slip) -> TangentialForce {
    TangentialForce {
        force: coulomb_friction(
            slip.normal_force,
            slip.friction,
            slip.velocity,
            slip.mass,
            slip.dt,
        ),
        stored_energy: 0.0,
    }
}

/// The Mindlin spring with history (see the module doc): updates `spring` (the elastic force
/// on body 1, N) for stiffness `stiffness` (N/m) and damping ratio `damping_ratio`.
#[inline]
pub fn mindlin_tangential(
    slip: &Slip,
    spring: &mut Vector,
    stiffness: f64,
    damping_ratio: f64,
) -> TangentialForce {
    if slip.normal_force <= 0.0 || stiffness <= 0.0 {
        *spring = Vector::ZERO;
        return TangentialForce {
            force: Vector::ZERO,
            stored_energy: 0.0,
        };
    }
    *spring = rotate_into_plane(*spring, slip.normal) - slip.velocity * (stiffness * slip.dt);
    let gamma = 2.0 * damping_ratio * (slip.mass * stiffness).sqrt();
    let damping = slip.velocity_now * gamma;
    let mut force = *spring - damping;
    let limit = slip.friction * slip.normal_force;
    let magnitude = force.length();
    if magnitude > limit {
        force *= limit / magnitude;
        *spring = force + damping;
    }
    TangentialForce {
        force,
        stored_energy: 0.5 * spring.length_squared() / stiffness,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn slip(v: Vector) -> Slip {
        Slip {
            normal: Vector::Z,
            velocity: v,
            velocity_now: v,
            mass: 0.01,
            normal_force: 1.0,
            friction: 0.3,
            dt: 1e-6,
        }
    }

    /// Held static: a constant slip of v for n steps loads the spring to k v n Δt (Hooke),
    /// until it reaches μ F_n, where it is capped.
    #[test]
    fn the_spring_loads_by_hooke_and_caps_at_coulomb() {
        let k = 1e5;
        let mut spring = Vector::ZERO;
        let s = Slip {
            velocity_now: Vector::ZERO,
            ..slip(Vector::new(1e-3, 0.0, 0.0))
        };
        for _ in 0..1000 {
            mindlin_tangential(&s, &mut spring, k, 0.0);
        }
        assert!((spring.x + k * 1e-3 * 1e-3).abs() < 1e-12, "{spring:?}");
        for _ in 0..10_000 {
            mindlin_tangential(&s, &mut spring, k, 0.0);
        }
        let f = mindlin_tangential(&s, &mut spring, k, 0.0);
        assert!((f.force.length() - 0.3).abs() < 1e-12 && f.force.x < 0.0);
    }

    /// The spring turns with the contact plane and keeps its length.
    #[test]
    fn the_spring_follows_the_plane() {
        let mut spring = Vector::new(0.1, 0.0, 0.0);
        let tilted = Slip {
            normal: Vector::new(0.6, 0.0, 0.8),
            ..slip(Vector::ZERO)
        };
        let f = mindlin_tangential(&tilted, &mut spring, 1e5, 0.0);
        assert!(f.force.dot(tilted.normal).abs() < 1e-15);
        assert!((f.force.length() - 0.1).abs() < 1e-15);
    }
}
