//! Moving (kinematic) walls: a belt drags a rod by friction at μg until the rod moves with it;
//! a rotating drum spins a rod lying along its axis up to rolling without slip; a gate that
//! slides away drops the rod it held, with the neighbour list rebuilt for the wall's motion
//! (the same run with rapier's pair list as the candidate source agrees).

mod common;
use common::insert_soft;
use rapier_rods::prelude::*;
use rapier_rods::wall::{shapes, MotionPhase, WallMotion};

const G: f64 = 9.81;
const R: f64 = 2e-3;
const L: f64 = 16e-3;

/// A soft material (E = 10 MPa, a few-µs step) with friction `mu` for every pair.
fn world(mu: f64, settings: DemSettings) -> (RodWorld, MaterialId) {
    let mut m = MaterialSet::new();
    let id = insert_soft(&mut m);
    m.set_default_pair(PairProperties::new(mu, 0.5)).unwrap();
    let mut w = RodWorld::with_settings(m, settings).unwrap();
    w.set_gravity(Vector::new(0.0, 0.0, -G)).unwrap();
    (w, id)
}

/// The rod's velocity along x at the sample times, on a plane belt moving at `belt` m/s
/// along x from t = 0, the rod lying on it along x (its line contact keeps it from pitching).
fn on_belt(mu: f64, belt: f64, times: &[f64]) -> Vec<(f64, f64)> {
    let (mut w, soft) = world(mu, DemSettings::default());
    let motion = WallMotion::constant(Vector::new(belt, 0.0, 0.0), Vector::ZERO);
    w.insert_wall(WallBuilder::plane(Vector::ZERO, Vector::Z, soft).moving(motion))
        .unwrap();
    let rod = w
        .insert_rod(
            RodBuilder::new(R, L, soft)
                .axis(Vector::X)
                .translation(Vector::new(0.0, 0.0, R)),
        )
        .unwrap();
    w.use_auto_time_step().unwrap();
    // it starts touching, and the belt starts at once: the normal force is mg within the
    // first contact time
    times
        .iter()
        .map(|&t| {
            w.advance(t - w.time()).unwrap();
            (w.time(), w.rod_body(rod).linvel().x)
        })
        .collect()
}

#[test]
fn a_belt_drags_a_rod_at_mu_g_until_it_moves_with_the_belt() {
    let (mu, belt) = (0.4, 0.2);
    let catch_up = belt / (mu * G); // 0.051 s
    let samples = on_belt(mu, belt, &[0.01, 0.02, 0.04, 0.07, 0.1]);
    for (t, v) in samples {
        let expected = (mu * G * t).min(belt);
        // the normal force builds up over the first contact time and the spring of the
        // Mindlin law stretches by μ m g / k_t before sliding: a few per cent early on
        assert!(
            (v - expected).abs() < 0.03 * expected,
            "t = {t:.3} s: v = {v:.5} m/s, analytic {expected:.5} (μg t until t = {catch_up:.3} s, then the belt's speed)"
        );
    }
}

#[test]
fn a_belt_without_friction_leaves_the_rod_at_rest() {
    let samples = on_belt(0.0, 0.2, &[0.05]);
    assert!(samples[0].1.abs() < 1e-9, "v = {}", samples[0].1);
}

#[test]
fn a_rotating_drum_spins_a_rod_on_its_floor_up_to_rolling_without_slip() {
    let mu = 0.5;
    let (mut w, soft) = world(mu, DemSettings::default());
    let (radius, length, omega) = (0.05, 0.04, 2.0);
    // the drum's axis along y through the origin; it turns about y at `omega` rad/s
    let drum = WallBuilder::mesh(shapes::drum(radius, length, 360).unwrap(), soft)
        .unwrap()
        .moving(WallMotion::constant(
            Vector::ZERO,
            Vector::new(0.0, omega, 0.0),
        ));
    let handle = w.insert_wall(drum).unwrap();
    // the rod along the axis, resting on the bottom (the panels' inner surface is at
    // radius R cos(π/360))
    let floor = radius * (std::f64::consts::PI / 360.0).cos();
    let rod = w
        .insert_rod(
            RodBuilder::new(R, L, soft)
                .axis(Vector::Y)
                .translation(Vector::new(0.0, 0.0, -floor + R)),
        )
        .unwrap();
    w.use_auto_time_step().unwrap();
    let shape = RodShape {
        radius: R,
        length: L,
    };
    let (m, (_, i_axis)) = (shape.mass(1000.0), shape.principal_inertia(1000.0));
    let surface = omega * floor;
    // Slipping, kinetic friction μ m g (the rod is near the bottom) accelerates the centre
    // at μ g and the spin at μ m g r / I, both moving the rod's lowest point along with the
    // drum's surface, which moves at Ω R: the slip closes at μ g (1 + m r² / I).
    let catch_up = surface / (mu * G * (1.0 + m * R * R / i_axis));
    let slip = |w: &RodWorld| {
        let b = w.rod_body(rod);
        let c = b.translation();
        let out = Vector::new(c.x, 0.0, c.z).normalize();
        let p = c + out * R;
        let rod_point = b.linvel() + b.angvel().cross(p - c);
        let drum_point = Vector::new(0.0, omega, 0.0).cross(p);
        (rod_point - drum_point).length()
    };
    let mut first_rolling = None;
    while w.time() < 3.0 * catch_up {
        w.advance(2e-4).unwrap();
        if first_rolling.is_none() && slip(&w) < 0.05 * surface {
            first_rolling = Some(w.time());
        }
    }
    let t = first_rolling.expect("the rod never stopped slipping");
    assert!(
        (t - catch_up).abs() < 0.1 * catch_up,
        "slip closed at t = {t:.4} s, analytic {catch_up:.4} s"
    );
    // and it keeps rolling without slip (to the creep of the tangential spring)
    w.advance(0.05).unwrap();
    assert!(slip(&w) < 0.02 * surface, "slip {} m/s", slip(&w));
    // the drum turned as scheduled, about its origin
    let body = &w.physics.bodies[handle.body.unwrap()];
    let (_, turned) = body.rotation().to_axis_angle();
    assert!(
        (turned - omega * w.time()).abs() < 1e-9,
        "turned {turned} rad"
    );
    assert!(body.mass_properties().world_com.length() < 1e-12);
}

/// A rod on a cuboid gate that slides away along x at 1 m/s from t = 0.02 s to 0.06 s: the
/// rod's height at 0.02 s (held), its pose at 0.1 s (tipping off the gate's edge and
/// falling), its height at 0.6 s (on the floor), and the list builds.
fn gate_drop(candidates: CandidateSource) -> (f64, Vector, f64, u64) {
    let settings = DemSettings {
        candidates,
        ..Default::default()
    };
    let (mut w, soft) = world(0.0, settings);
    // a floor 10 cm below
    w.insert_wall(WallBuilder::plane(
        Vector::new(0.0, 0.0, -0.1),
        Vector::Z,
        soft,
    ))
    .unwrap();
    let open = WallMotion::new(
        vec![MotionPhase {
            linvel: Vector::new(1.0, 0.0, 0.0),
            angvel: Vector::ZERO,
            start: 0.02,
            end: 0.06,
        }],
        "gate",
    )
    .unwrap();
    let half = Vector::new(0.015, 0.015, 0.002);
    let gate = WallBuilder::cuboid(
        half,
        Pose::from_translation(Vector::new(0.0, 0.0, -half.z)),
        soft,
    )
    .moving(open);
    w.insert_wall(gate).unwrap();
    let rod = w
        .insert_rod(
            RodBuilder::new(R, L, soft)
                .axis(Vector::X)
                .translation(Vector::new(0.0, 0.0, R)),
        )
        .unwrap();
    w.set_time_step(4e-6).unwrap();
    w.advance(0.02).unwrap();
    let z_held = w.rod_body(rod).translation().z;
    w.advance(0.08).unwrap();
    let falling = w.rod_body(rod).translation();
    w.advance(0.5).unwrap();
    (
        z_held,
        falling,
        w.rod_body(rod).translation().z,
        w.dem.list_builds(),
    )
}

#[test]
fn a_gate_that_slides_away_drops_the_rod_and_both_candidate_sources_agree() {
    let (held, falling, end, builds) = gate_drop(CandidateSource::NeighborList);
    // held on the gate (less than a micrometre of static overlap under mg at E = 10 MPa)
    assert!((held - R).abs() < 2e-5, "z = {held} while the gate is shut");
    // the gate's edge passes the rod's centre 15 mm on, at t = 0.035 s: the rod tips off,
    // falls and comes to rest on the floor 10 cm below (a free fall from 0.035 s would have
    // taken it 2 cm down by 0.1 s)
    assert!(
        falling.z < -0.01 && falling.z > -0.03,
        "z = {} at 0.1 s",
        falling.z
    );
    assert!(
        (end - (-0.1 + R)).abs() < 1e-4,
        "z = {end} at the end (floor at -0.1 m)"
    );
    assert!(
        builds > 3,
        "the list was rebuilt as the gate moved ({builds} builds)"
    );
    let (held_np, falling_np, end_np, _) = gate_drop(CandidateSource::NarrowPhase);
    assert!((held - held_np).abs() < 1e-9, "{held} {held_np}");
    assert!(
        (falling - falling_np).length() < 1e-6,
        "{falling:?} {falling_np:?}"
    );
    assert!((end - end_np).abs() < 1e-5, "{end} {end_np}");
}
