//! Coulomb friction, eq 7: `F_t = -μ F_n δ̇_t / |δ̇_t|`.
//!
//! **Zero slip.** Eq 7 is undefined at `δ̇_t = 0` and, taken literally in an explicit step,
//! makes a resting contact chatter: the full `μ F_n` reverses the slip within one step. Here the
//! friction is eq 7 while it cannot stop the slip in one step, and otherwise exactly the force
//! that does (`m_t |δ̇_t| / Δt`, with `m_t` the effective mass of the contact in the tangential
//! direction, rotation included). That is a discrete static friction without a spring or
//! per-contact history: a rod that friction can hold on a slope stays put up to a creep of
//! `a_t Δt` (m/s), the slip that the unbalanced tangential acceleration `a_t` builds in one
//! step before friction removes it again (5 µm/s for `g sin 30°` at Δt = 1 µs), and one on a
//! steeper slope slides with the full `μ F_n`, at `g (sin θ - μ cos θ)`. The stick limit is
//! per contact point: a body held at n points can overshoot to a reversed slip of at most
//! `(n - 1) μ F_n Δt / m`, which the next step removes.

use rapier3d_f64::math::Vector;

/// Tangential friction force (N) of eq 7 on the body whose contact point slides at
/// `tangential_velocity` (m/s, relative to the other body, normal part removed), under normal
/// force `normal_force` (N) with coefficient `friction`, limited to the force that stops the slip
/// within `dt` (s) for the tangential effective mass `tangential_mass` (kg).
pub fn coulomb_friction(
    normal_force: f64,
    friction: f64,
    tangential_velocity: Vector,
    tangential_mass: f64,
    dt: f64,
) -> Vector {
    let speed = tangential_velocity.length();
    if speed == 0.0 || normal_force <= 0.0 || friction <= 0.0 {
        return Vector::ZERO;
    }
    let sliding = friction * normal_force;
    let sticking = tangential_mass * speed / dt;
    -tangential_velocity * (sliding.min(sticking) / speed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slides_with_full_coulomb_and_stops_without_reversal() {
        let v = Vector::new(0.3, -0.4, 0.0); // |v| = 0.5 m/s
        let f = coulomb_friction(2.0, 0.25, v, 0.01, 1e-6);
        assert!((f.length() - 0.5).abs() < 1e-15); // μ F_n
        assert!(f.dot(v) < 0.0 && f.cross(v).length() < 1e-15); // opposes the slip
                                                                // a slow slip: the force that stops it in one step, no more
        let slow = Vector::new(1e-6, 0.0, 0.0);
        let f = coulomb_friction(2.0, 0.25, slow, 0.01, 1e-6);
        assert!((f.x + 0.01 * 1e-6 / 1e-6).abs() < 1e-15);
        assert_eq!(
            coulomb_friction(2.0, 0.25, Vector::ZERO, 0.01, 1e-6),
            Vector::ZERO
        );
    }
}
