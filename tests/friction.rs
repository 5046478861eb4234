//! On an incline: a rod its friction can hold stays put (under the Mindlin spring, at the
//! spring's static deflection; under eq 7, up to its stated creep g sin θ Δt), one on a
//! steeper slope slides at g (sin θ - μ cos θ).

mod common;
use common::*;
use rapier_rods::contact::TangentialModel;
use rapier_rods::prelude::*;

fn rod_on_slope(angle_deg: f64, mu: f64, duration: f64) -> (f64, f64, f64) {
    rod_on_slope_with(angle_deg, mu, duration, TangentialModel::Mindlin)
}

fn rod_on_slope_with(
    angle_deg: f64,
    mu: f64,
    duration: f64,
    tangential: TangentialModel,
) -> (f64, f64, f64) {
    let mut materials = MaterialSet::paper();
    materials
        .set_default_pair(PairProperties {
            tangential,
            ..PairProperties::new(mu, 0.3)
        })
        .unwrap();
    let (brass, abs) = (materials.id("brass").unwrap(), materials.id("abs").unwrap());
    let mut w = RodWorld::new(materials);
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

/// Eq 7 has no spring: a held rod creeps by its one-step stick limit, g sin θ Δt a second
/// (the law's documented defect, bounded here).
#[test]
fn under_eq_7_a_held_rod_creeps_at_most_its_stated_rate() {
    let (x, t, dt) = rod_on_slope_with(10.0, 0.3, 0.05, TangentialModel::Coulomb);
    let creep = 9.81 * 10f64.to_radians().sin() * dt; // m/s
    assert!(
        x.abs() <= creep * t * 1.5,
        "moved {x} m in {t} s (creep bound {} m)",
        creep * t
    );
}

/// The Mindlin spring holds the rod where its force balances the weight along the slope. The
/// contact point sits at x = F/k_t, F = m g sin θ, k eq 4's slope by hand, and k_t the
/// model's tangential stiffness, 2(1 - ν)/(2 - ν) k for equal Poisson ratios (0.788 at
/// ν = 0.35): Mindlin's (1949) ratio for a point contact, which the crate takes for every
/// contact, lines included (a modelling choice, typed here; the statics below are not); and the friction at the contact, r below the centre, tips the rod until the line's
/// springs (k/L per metre, a moment stiffness of k L²/12) balance its moment r F, which moves
/// the centre r φ = 12 r² F/(k L²) further (0.27% here). The caps' share of the stiffness
/// (2e-4) is within the bound; without the tilt the bound fails. It does not creep: the same
/// at twice the time.
#[test]
fn under_the_mindlin_spring_a_held_rod_sits_at_its_static_deflection() {
    let (m, k) = (brass_rod_mass(), brass_on_abs_line_stiffness());
    let nu = 0.35;
    let k_t = 2.0 * (1.0 - nu) / (2.0 - nu) * k;
    let force = m * 9.81 * 10f64.to_radians().sin();
    let expected = force / k_t + 12.0 * R * R * force / (k * L * L);
    for duration in [0.05, 0.1] {
        let (x, ..) = rod_on_slope(10.0, 0.3, duration);
        assert!(
            rel(x, expected) < 5e-4,
            "x = {x:e} m at {duration} s, expected {expected:e} m"
        );
    }
}
