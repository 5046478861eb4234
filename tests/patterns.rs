//! Each of the six patterns set up with real rapier bodies: the pattern found, the direction
//! of the force on each body and its magnitude against the paper's formula, typed here from
//! the paper (the code's own stiffness functions are not used for the expected values, except
//! eq 14's elliptic factor, which `stiffness` tests against its 90° limit and eq 19).

mod common;
use common::*;
use rapier_rods::contact::stiffness::inclined_cylinder_factor;
use rapier_rods::prelude::*;

const DELTA: f64 = 1e-6;
const NU: f64 = 0.35;

/// One step from rest without gravity: the contact of the first rod and its force.
fn single_contact(w: &mut RodWorld, first: RodHandle) -> (ContactRecord, Vector) {
    w.set_time_step(1e-8).unwrap();
    w.step();
    assert_eq!(w.contacts().len(), 1, "contacts: {:?}", w.contacts());
    let c = w.contacts()[0];
    assert_eq!(c.body1, first.body);
    (c, w.rod_body(first).user_force())
}

fn compliance(e: f64) -> f64 {
    (1.0 - NU * NU) / e
}

#[test]
fn cylinder_on_wall() {
    let (mut w, _, brass, abs) = world(0.0, 0.5);
    w.insert_wall(WallBuilder::plane(Vector::ZERO, Vector::Z, abs))
        .unwrap();
    let rod = w
        .insert_rod(
            RodBuilder::new(R, L, brass)
                .axis(Vector::X)
                .translation(Vector::new(0.0, 0.0, R - DELTA)),
        )
        .unwrap();
    let (c, f) = single_contact(&mut w, rod);
    assert_eq!(c.pattern(), ContactPattern::CylinderWall);
    // eqs 3-5 along the generator, and eq 9 at each end's deepest point (as deep)
    let (ep, ew) = (103e9, 2.65e9);
    let k9 = 4.0 * R.sqrt() / 3.0 * ep * ew / ((1.0 - NU * NU) * ew + (1.0 - NU * NU) * ep);
    let expected =
        line_k(L, R, compliance(ep) + compliance(ew)) * DELTA + 2.0 * k9 * DELTA.powf(1.5);
    assert!(
        rel(c.forces.normal_force, expected) < 1e-6,
        "{} vs {expected}",
        c.forces.normal_force
    );
    assert!((f - Vector::Z * expected).length() < 1e-6 * expected);
    assert!(w.rod_body(rod).user_torque().length() < 1e-9 * expected);
}

#[test]
fn cap_on_wall() {
    let (mut w, _, brass, abs) = world(0.0, 0.5);
    w.insert_wall(WallBuilder::plane(Vector::ZERO, Vector::Z, abs))
        .unwrap();
    let rod = w
        .insert_rod(RodBuilder::new(R, L, brass).translation(Vector::new(
            0.0,
            0.0,
            0.5 * L + R - DELTA,
        )))
        .unwrap();
    let (c, f) = single_contact(&mut w, rod);
    assert_eq!(c.pattern(), ContactPattern::CapWall);
    // eq 9 as printed
    let (ep, ew) = (103e9, 2.65e9);
    let k = 4.0 * R.sqrt() / 3.0 * ep * ew / ((1.0 - NU * NU) * ew + (1.0 - NU * NU) * ep);
    let expected = k * DELTA.powf(1.5);
    assert!(rel(c.forces.normal_force, expected) < 1e-9);
    assert!((f - Vector::Z * expected).length() < 1e-9 * expected);
}

#[test]
fn cap_on_cap() {
    let (mut w, _, brass, _) = world(0.0, 0.5);
    let a = w
        .insert_rod(RodBuilder::new(R, L, brass).axis(Vector::X))
        .unwrap();
    w.insert_rod(
        RodBuilder::new(R, L, brass)
            .axis(Vector::X)
            .translation(Vector::new(L + 2.0 * R - DELTA, 0.0, 0.0)),
    )
    .unwrap();
    let (c, f) = single_contact(&mut w, a);
    assert_eq!(c.pattern(), ContactPattern::CapCap);
    let k = (2.0 * R).sqrt() * 103e9 / (3.0 * (1.0 - NU * NU)); // eq 10
    let expected = k * DELTA.powf(1.5);
    assert!(rel(c.forces.normal_force, expected) < 1e-9);
    assert!((f + Vector::X * expected).length() < 1e-9 * expected); // A pushed back along -x
}

#[test]
fn cap_on_cylinder() {
    let (mut w, _, brass, _) = world(0.0, 0.5);
    // B stands on A's middle: a T, B's cap pressing down on A's cylinder
    let b = w
        .insert_rod(RodBuilder::new(R, L, brass).translation(Vector::new(
            0.0,
            0.0,
            0.5 * L + 2.0 * R - DELTA,
        )))
        .unwrap();
    w.insert_rod(RodBuilder::new(R, L, brass).axis(Vector::X))
        .unwrap();
    let (c, f) = single_contact(&mut w, b);
    assert_eq!(c.pattern(), ContactPattern::CapCylinder);
    let k = 0.974f64.powf(-1.5) * (8.0 * R / 27.0).sqrt() * 103e9 / (1.0 - NU * NU); // eq 11
    let expected = k * DELTA.powf(1.5);
    assert!(rel(c.forces.normal_force, expected) < 1e-9);
    assert!((f - Vector::Z * expected).length() < 1e-9 * expected);
}

#[test]
fn parallel_cylinders_with_partial_overlap() {
    let (mut w, acrylic, _, _) = world(0.0, 0.5);
    let a = w
        .insert_rod(RodBuilder::new(R, L, acrylic).axis(Vector::X))
        .unwrap();
    // side by side, shifted along the axis by a quarter of L: the axes overlap over 3L/4
    w.insert_rod(
        RodBuilder::new(R, L, acrylic)
            .axis(Vector::X)
            .translation(Vector::new(0.25 * L, 2.0 * R - DELTA, 0.0)),
    )
    .unwrap();
    let (c, f) = single_contact(&mut w, a);
    assert_eq!(c.pattern(), ContactPattern::ParallelCylinders);
    // eqs 12-13 with L the overlap of the axes, radius r/2, 2(1-ν²)/E
    let overlap = 0.75 * L;
    let expected = line_k(overlap, R / 2.0, 2.0 * compliance(3.14e9)) * DELTA;
    assert!(
        rel(c.forces.normal_force, expected) < 1e-6,
        "{} vs {expected}",
        c.forces.normal_force
    );
    assert!(rel(c.forces.contact_length, overlap) < 1e-9);
    assert!((f + Vector::Y * expected).length() < 1e-6 * expected);
    // applied at the middle of the common stretch (x = L/8 from A's centre)
    let torque = w.rod_body(a).user_torque();
    let expected_torque = Vector::new(0.125 * L, -R, 0.0).cross(-Vector::Y * expected);
    assert!((torque - expected_torque).length() < 1e-4 * expected_torque.length());
}

#[test]
fn inclined_cylinders() {
    for deg in [90.0f64, 60.0, 30.0] {
        let (mut w, acrylic, _, _) = world(0.0, 0.5);
        let a = w
            .insert_rod(RodBuilder::new(R, L, acrylic).axis(Vector::X))
            .unwrap();
        let t = deg.to_radians();
        w.insert_rod(
            RodBuilder::new(R, L, acrylic)
                .axis(Vector::new(t.cos(), t.sin(), 0.0))
                .translation(Vector::new(0.0, 0.0, 2.0 * R - DELTA)),
        )
        .unwrap();
        let (c, f) = single_contact(&mut w, a);
        assert_eq!(c.pattern(), ContactPattern::InclinedCylinders, "{deg}°");
        // eq 14
        let k = 2.0 / 3.0 * R.sqrt() * inclined_cylinder_factor(t) * 3.14e9 / (1.0 - NU * NU);
        let expected = k * DELTA.powf(1.5);
        assert!(
            rel(c.forces.normal_force, expected) < 1e-5,
            "{deg}°: {} vs {expected}",
            c.forces.normal_force
        );
        assert!((f + Vector::Z * expected).length() < 1e-5 * expected);
    }
}

/// L = 0 is a sphere: whatever its axis, the cap law of eq 9 with the whole overlap.
#[test]
fn sphere_on_wall_takes_the_whole_overlap() {
    for axis in [Vector::X, Vector::new(1.0, 0.0, 0.3), Vector::Z] {
        let (mut w, _, brass, abs) = world(0.0, 0.5);
        w.insert_wall(WallBuilder::plane(Vector::ZERO, Vector::Z, abs))
            .unwrap();
        let ball = w
            .insert_rod(
                RodBuilder::new(R, 0.0, brass)
                    .axis(axis)
                    .translation(Vector::new(0.0, 0.0, R - DELTA)),
            )
            .unwrap();
        let (c, _) = single_contact(&mut w, ball);
        assert_eq!(c.pattern(), ContactPattern::CapWall);
        let (ep, ew) = (103e9, 2.65e9);
        let k = 4.0 * R.sqrt() / 3.0 * ep * ew / ((1.0 - NU * NU) * ew + (1.0 - NU * NU) * ep);
        assert!(
            rel(c.forces.normal_force, k * DELTA.powf(1.5)) < 1e-9,
            "axis {axis:?}"
        );
    }
}
