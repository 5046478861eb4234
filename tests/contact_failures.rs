//! The contact failures measured against the first stage (issue 7), each reproduced: they
//! failed there and must pass now.
//!
//! 1. End-aligned side-by-side rods whose common stretch is shorter than the line contact's
//!    width: the first stage fell through to eq 14 at a clamped angle (1.15e4 N at δ = 1e-7 m
//!    where neighbouring configurations give 0.1 N).
//! 2. A common stretch of 2r at a tilt of 1e-6 rad: cap on cylinder (0.094 N) just below, the
//!    line law (6.87 N) at 2r.
//! 3. Restitution at the contact point of off-centre impacts (a rod landing on one cap).
//! 4. Friction on a rod at rest (flat on a floor; on a 10° slope).
//! 5. A rod past a cuboid's edge (carried by an unbounded plane before).

mod common;
use common::*;
use rapier_rods::contact::Junctions;
use rapier_rods::prelude::*;

const BRASS_E: f64 = 103e9;
const NU: f64 = 0.35;

/// A rod beside rod A (along x, centred at the origin), parallel, its axis 2r - δ away in z,
/// shifted along x so that the two cylinders share a stretch of `stretch` (m; negative: an
/// axial gap), turned about z by `tilt` (rad).
fn neighbour(stretch: f64, delta: f64, tilt: f64) -> rapier_rods::contact::geometry::RodAxis {
    paper_rod(
        Vector::new(L - stretch, 0.0, 2.0 * R - delta),
        Vector::new(tilt.cos(), tilt.sin(), 0.0),
    )
}

/// Largest ratio of the forces of neighbouring samples, and the largest force.
fn worst_step(forces: &[f64]) -> (f64, f64) {
    let mut ratio = 1.0f64;
    for w in forces.windows(2) {
        if w[0] > 0.0 && w[1] > 0.0 {
            ratio = ratio.max(w[0] / w[1]).max(w[1] / w[0]);
        }
    }
    (ratio, forces.iter().copied().fold(0.0, f64::max))
}

#[test]
fn end_aligned_neighbours_give_no_force_spike() {
    let pair = elastic_pair(BRASS_E, NU);
    let a = paper_rod(Vector::ZERO, Vector::X);
    for junctions in [Junctions::Paper, Junctions::Blended] {
        for delta in [1e-7, 1e-6] {
            for tilt in [0.0, 1e-5] {
                // the common stretch from an axial gap of 1 µm to 10 µm, fine steps
                let forces: Vec<f64> = (0..=2200)
                    .map(|k| {
                        let stretch = -1e-6 + 1e-6 * k as f64 / 200.0;
                        static_rod_force(&a, &neighbour(stretch, delta, tilt), &pair, junctions)
                            .map_or(0.0, |f| f.1)
                    })
                    .collect();
                let (ratio, largest) = worst_step(&forces);
                // independent bound: eq 11 (cap on cylinder, the stiffest point law at this
                // overlap) times 3, typed from the paper: 0.974^-1.5 sqrt(8r/27) E/(1-ν²) δ^1.5
                let eq11 = 0.974f64.powf(-1.5) * (8.0 * R / 27.0).sqrt() * BRASS_E
                    / (1.0 - NU * NU)
                    * delta.powf(1.5);
                println!(
                    "{junctions:?}, δ = {delta:e}, tilt {tilt:e}: neighbour ratio {ratio:.3}, largest {largest:.4} N (eq 11: {eq11:.4} N)"
                );
                assert!(ratio < 2.0, "neighbour ratio {ratio}");
                assert!(
                    largest < 3.0 * eq11,
                    "largest {largest} N against eq 11 {eq11} N"
                );
            }
        }
    }
}

#[test]
fn a_rod_sliding_past_a_fixed_parallel_rod_is_not_kicked() {
    // The first stage kicked a rod sliding at 0.1 m/s past the end of a fixed parallel rod to
    // 0.27 m/s sideways. Frictionless: the sideways speed can only come from the normal force.
    let (mut w, _, brass, _) = world(0.0, 0.6);
    w.insert_rod(RodBuilder::new(R, L, brass).axis(Vector::X).fixed(true))
        .unwrap();
    // end-aligned beside it, 1e-7 m of overlap, overlapping by 2 µm along x, sliding away
    let rod = w
        .insert_rod(
            RodBuilder::new(R, L, brass)
                .axis(Vector::X)
                .translation(Vector::new(L - 2e-6, 0.0, 2.0 * R - 1e-7))
                .linvel(Vector::new(0.1, 0.0, 0.0)),
        )
        .unwrap();
    w.use_auto_time_step().unwrap();
    w.advance(2e-4).unwrap();
    let v = w.rod_body(rod).linvel();
    // the elastic energy of 1e-7 m of overlap cannot give more than sqrt(2 E/m); bound 1 mm/s
    assert!(
        v.z.abs() < 1e-3 && (v.x - 0.1).abs() < 1e-6,
        "velocity after {v:?}"
    );
}

#[test]
fn a_common_stretch_of_two_radii_is_continuous() {
    let pair = elastic_pair(BRASS_E, NU);
    let a = paper_rod(Vector::ZERO, Vector::X);
    for junctions in [Junctions::Paper, Junctions::Blended] {
        let f = |stretch: f64| {
            static_rod_force(&a, &neighbour(stretch, 1e-7, 1e-6), &pair, junctions)
                .unwrap()
                .1
        };
        let (below, at) = (f(2.0 * R * (1.0 - 1e-9)), f(2.0 * R));
        // the line law over the stretch by hand: eq 13's fitted slope (eq 5) for L = 2r,
        // R* = r/2, times δ (the depth varies by 4e-9 m over the stretch at this tilt)
        let by_hand = line_k(2.0 * R, 0.5 * R, 2.0 * (1.0 - NU * NU) / BRASS_E) * 1e-7;
        println!("{junctions:?}: stretch 2r(1-1e-9): {below:.4} N, 2r: {at:.4} N, eq 13 by hand {by_hand:.4} N");
        assert!((below / at - 1.0).abs() < 1e-6, "{below} vs {at}");
        assert!((at / by_hand - 1.0).abs() < 0.05, "{at} vs eq 13 {by_hand}");
    }
}

/// Steps `w` until its bodies have touched and come apart again.
fn step_through_one_contact(w: &mut RodWorld) {
    let mut touched = false;
    for _ in 0..2_000_000 {
        w.step();
        if !w.contacts().is_empty() {
            touched = true;
        } else if touched {
            return;
        }
    }
    assert!(touched, "the bodies never touched");
}

/// A brass rod tilted by `tilt` (rad) from the floor lands on its lower cap at 0.5 m/s, μ = 0:
/// the normal velocity of the contact point after the impact over the one before.
fn cap_landing_rebound(tilt: f64, e: f64) -> f64 {
    let (mut w, _, brass, abs) = world(0.0, e);
    w.insert_wall(WallBuilder::plane(Vector::ZERO, Vector::Z, abs))
        .unwrap();
    let axis = Vector::new(tilt.cos(), 0.0, tilt.sin());
    let lift = 0.5 * L * tilt.sin() + R + 1e-6;
    let rod = w
        .insert_rod(
            RodBuilder::new(R, L, brass)
                .axis(axis)
                .translation(Vector::new(0.0, 0.0, lift))
                .linvel(Vector::new(0.0, 0.0, -0.5)),
        )
        .unwrap();
    w.set_impact_speed(0.5).unwrap();
    w.use_auto_time_step().unwrap();
    let tip_velocity = |w: &RodWorld| {
        let rb = w.rod_body(rod);
        let tip = rb.translation() - (*rb.rotation() * Vector::Z) * (0.5 * L) - Vector::Z * R;
        (rb.linvel() + rb.angvel().cross(tip - rb.translation())).z
    };
    let before = tip_velocity(&w);
    step_through_one_contact(&mut w);
    tip_velocity(&w) / -before
}

#[test]
fn off_centre_impacts_rebound_at_e_at_the_contact_point() {
    for deg in [90.0f64, 60.0, 30.0, 10.0, 5.0] {
        let got = cap_landing_rebound(deg.to_radians(), 0.6);
        println!("tilt {deg}°: contact-point rebound {got:.4} (e = 0.6)");
        assert!((got - 0.6).abs() < 0.02 * 0.6, "tilt {deg}°: {got}");
    }
}

/// A brass rod lying across an ABS floor inclined at `angle` (rad) along the rod's axis,
/// μ = 0.3, released at rest: its speed and the friction over m g sin θ after `time` (s).
fn resting_rod(angle: f64, time: f64) -> (f64, f64) {
    let (mut w, _, brass, abs) = world(0.3, 0.3);
    let g = 9.81;
    w.set_gravity(Vector::new(g * angle.sin(), 0.0, -g * angle.cos()))
        .unwrap();
    w.insert_wall(WallBuilder::plane(Vector::ZERO, Vector::Z, abs))
        .unwrap();
    let rod = w
        .insert_rod(
            RodBuilder::new(R, L, brass)
                .axis(Vector::X)
                .translation(Vector::new(0.0, 0.0, R)),
        )
        .unwrap();
    w.use_auto_time_step().unwrap();
    w.advance(time).unwrap();
    let m = w.rod_body(rod).mass();
    let friction: f64 = w
        .contacts()
        .iter()
        .map(|c| c.forces.tangential_force.x)
        .sum();
    let expected = -m * g * angle.sin();
    let ratio = if angle > 0.0 {
        friction / expected
    } else {
        friction
    };
    (w.rod_body(rod).linvel().length(), ratio)
}

#[test]
fn friction_settles_on_a_rod_at_rest() {
    let (v, f) = resting_rod(0.0, 0.02);
    println!("flat: |v| = {v:e} m/s, friction {f:e} N");
    assert!(v < 1e-9 && f.abs() < 1e-9, "flat: |v| = {v}, friction {f}");
    let (v, ratio) = resting_rod(10f64.to_radians(), 0.02);
    println!("10°: |v| = {v:e} m/s, friction / m g sin θ = {ratio}");
    assert!(v < 1e-9, "10°: |v| = {v}");
    assert!(
        (ratio - 1.0).abs() < 0.01,
        "10°: friction / m g sin θ = {ratio}"
    );
}

#[test]
fn a_rod_past_a_cuboid_edge_tips_off() {
    // a floor box ending at x = 0; the rod lies along x with 60% of its length past the edge
    let (mut w, _, brass, abs) = world(0.5, 0.3);
    w.set_gravity(Vector::new(0.0, 0.0, -9.81)).unwrap();
    w.insert_wall(WallBuilder::cuboid(
        Vector::new(0.5, 0.5, 0.05),
        Pose::from_translation(Vector::new(-0.5, 0.0, -0.05)),
        abs,
    ))
    .unwrap();
    let rod = w
        .insert_rod(
            RodBuilder::new(R, L, brass)
                .axis(Vector::X)
                .translation(Vector::new(0.1 * L, 0.0, R)),
        )
        .unwrap();
    w.use_auto_time_step().unwrap();
    let t = 0.02;
    w.advance(t).unwrap();
    let rb = w.rod_body(rod);
    let tilt = -(*rb.rotation() * Vector::Z).z.asin();
    // a rigid rod pivoting on the edge, its centre d past it: α = g d / (k² + d²), k² = I_x/m
    let d = 0.1 * L;
    let shape = RodShape {
        radius: R,
        length: L,
    };
    let (ix, _) = shape.principal_inertia(1.0);
    let alpha = 9.81 * d / (ix / shape.mass(1.0) + d * d);
    let expected = 0.5 * alpha * t * t;
    println!("after {t} s: tilt {tilt:.5} rad, pivot theory {expected:.5} rad");
    assert!(
        (tilt / expected - 1.0).abs() < 0.1,
        "tilt {tilt} vs {expected}"
    );
}

/// Two free, frictionless brass rods in zero gravity, one lying on the other skewed by `skew`
/// (rad: 1e-3 is a line contact, larger skews blend into and become crossed cylinders), shifted along their axes so that the
/// common stretch lies to one side of the axes' closest points, pressed 1 µm into each other:
/// the angular velocity of each about its own axis after they spring apart, over its
/// transverse angular velocity.
fn axial_spin_after_a_skewed_contact(skew: f64) -> [f64; 2] {
    let (mut w, _, brass, _) = world(0.0, 0.6);
    w.set_gravity(Vector::ZERO).unwrap();
    let below = w
        .insert_rod(
            RodBuilder::new(R, L, brass)
                .axis(Vector::X)
                .translation(Vector::new(0.4 * L, 0.0, 0.0)),
        )
        .unwrap();
    let above = w
        .insert_rod(
            RodBuilder::new(R, L, brass)
                .axis(Vector::new(skew.cos(), skew.sin(), 0.0))
                .translation(Vector::new(0.0, 0.0, 2.0 * R - 1e-6)),
        )
        .unwrap();
    w.use_auto_time_step().unwrap();
    step_through_one_contact(&mut w);
    [below, above].map(|rod| {
        let rb = w.rod_body(rod);
        let axis = *rb.rotation() * Vector::Z;
        let axial = rb.angvel().dot(axis);
        let transverse = (rb.angvel() - axis * axial).length();
        assert!(transverse > 0.0, "the contact turned the rod");
        axial.abs() / transverse
    })
}

#[test]
fn a_frictionless_contact_does_not_spin_a_rod_about_its_axis() {
    // A smooth surface of revolution takes a frictionless force only along its normal, which
    // passes through its axis: no moment about the axis, whatever the contact's pattern.
    for skew in [1e-3f64, 3e-3, 1e-2, 0.3] {
        let ratios = axial_spin_after_a_skewed_contact(skew);
        println!("skew {skew} rad: axial / transverse angular velocity {ratios:?}");
        for r in ratios {
            assert!(r < 1e-9, "skew {skew}: axial spin {r} of the transverse");
        }
    }
}
