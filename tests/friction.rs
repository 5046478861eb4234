//! Eq 7 on an incline: a rod its friction can hold stays put (up to the stated creep,
//! g sin θ Δt), one on a steeper slope slides at g (sin θ - μ cos θ).

mod common;
use common::*;
use rapier_rods::prelude::*;

fn rod_on_slope(angle_deg: f64, mu: f64, duration: f64) -> (f64, f64, f64) {
    let (mut w, _, brass, abs) = world(mu, 0.3);
    let t = angle_deg.to_radians();
    let g = 9.81;
    w.set_gravity(Vector::new(g * t.sin(), 0.0, -g * t.cos()))
        .unwrap();
    w.insert_wall(WallBuilder::plane(Vector::ZERO, Vector::Z, abs))
        .unwrap();
    let (m, k) = (brass_rod_mass(), brass_on_abs_line_stiffness());
    // start at the static overlap, at rest
    let z0 = R - m * g * t.cos() / k;
    let rod = w
        .insert_rod(
            RodBuilder::new(R, L, brass)
                .axis(Vector::X)
                .translation(Vector::new(0.0, 0.0, z0)),
        )
        .unwrap();
    let dt = w.use_auto_time_step().unwrap();
    w.advance(duration).unwrap();
    (w.rod_body(rod).translation().x, w.time(), dt)
}

#[test]
fn slides_at_the_coulomb_rate_on_a_steep_slope() {
    let (x, t, _) = rod_on_slope(30.0, 0.3, 0.05);
    let a = 9.81 * (30f64.to_radians().sin() - 0.3 * 30f64.to_radians().cos());
    let expected = 0.5 * a * t * t;
    assert!(rel(x, expected) < 0.01, "x = {x}, expected {expected}");
}

#[test]
fn stays_put_on_a_slope_friction_can_hold() {
    let (x, t, dt) = rod_on_slope(10.0, 0.3, 0.05);
    let creep = 9.81 * 10f64.to_radians().sin() * dt; // m/s
    assert!(
        x.abs() <= creep * t * 1.5,
        "moved {x} m in {t} s (creep bound {} m)",
        creep * t
    );
}
