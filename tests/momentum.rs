//! Newton's third law for the whole contact, torques included: two free rods colliding
//! off-centre and obliquely, with friction and spin, keep their total linear momentum and their
//! total angular momentum (about the pair's centre of mass), in every contact pattern and with
//! each tangential law and rolling resistance. The laws give the second body the first's force
//! reversed; the angular-momentum balance also asks that the two torques, taken about each
//! body's own centre of mass, add up to the moment of that force about the other: τ₁ + τ₂ =
//! (x₂ - x₁) × F, wherever the spots, the contact point and the rolling couple sit. A lever or a
//! sign wrong anywhere in the torques breaks it by the size of the angular momentum the two
//! rods exchange.

mod common;
use common::*;
use rapier_rods::contact::TangentialModel;
use rapier_rods::prelude::*;

/// The rods' total linear momentum (kg m/s) and total angular momentum about `origin` (kg m²/s):
/// orbital, m x × v, plus spin, I ω with I the body's world inertia tensor.
fn momenta(w: &RodWorld, rods: &[RodHandle], origin: Vector) -> (Vector, Vector) {
    let (mut p, mut l) = (Vector::ZERO, Vector::ZERO);
    for &rod in rods {
        let rb = w.rod_body(rod);
        let mp = &rb.mass_properties().local_mprops;
        let frame = *rb.rotation() * mp.principal_inertia_local_frame;
        let spin = frame * (frame.inverse() * rb.angvel() * mp.principal_inertia());
        let com = rb.mass_properties().world_com;
        p += rb.linvel() * rb.mass();
        l += (com - origin).cross(rb.linvel() * rb.mass()) + spin;
    }
    (p, l)
}

/// One rod's angular momentum about `origin` (kg m²/s), orbital and spin: what it gains or
/// loses shows that the contact exchanged some.
fn angular_momentum_of(w: &RodWorld, rod: RodHandle, origin: Vector) -> Vector {
    momenta(w, &[rod], origin).1
}

struct Collision {
    name: &'static str,
    a: RodBuilder,
    b: RodBuilder,
    pattern: ContactPattern,
}

/// Runs one collision to separation; returns (|Δp|/|p|, |ΔL|/|L exchanged|, patterns seen).
fn collide(c: Collision, props: PairProperties) -> (f64, f64, Vec<ContactPattern>) {
    let mut materials = MaterialSet::paper();
    materials.set_default_pair(props).unwrap();
    let mut w = RodWorld::new(materials);
    w.set_gravity(Vector::ZERO).unwrap();
    let rods = [w.insert_rod(c.a).unwrap(), w.insert_rod(c.b).unwrap()];
    w.use_auto_time_step().unwrap();
    let origin = {
        let (ra, rb) = (w.rod_body(rods[0]), w.rod_body(rods[1]));
        let (ma, mb) = (ra.mass(), rb.mass());
        (ra.mass_properties().world_com * ma + rb.mass_properties().world_com * mb) / (ma + mb)
    };
    let (p0, l0) = momenta(&w, &rods, origin);
    let l_a0 = angular_momentum_of(&w, rods[0], origin);
    let mut patterns = Vec::new();
    let mut touched = false;
    for _ in 0..2_000_000 {
        w.step();
        match w.contacts().first() {
            Some(record) => {
                touched = true;
                if !patterns.contains(&record.pattern()) {
                    patterns.push(record.pattern());
                }
            }
            None if touched => break,
            None => {}
        }
    }
    assert!(
        touched,
        "{}: the rods never touched (t = {} s, {} steps)",
        c.name,
        w.time(),
        w.steps()
    );
    let (p1, l1) = momenta(&w, &rods, origin);
    // the angular momentum rod A gained or lost: the scale of what a wrong torque would break
    let exchanged = (angular_momentum_of(&w, rods[0], origin) - l_a0).length();
    assert!(
        exchanged > 1e-3 * l0.length(),
        "{}: the contact exchanged no angular momentum ({exchanged:e} of {:e})",
        c.name,
        l0.length()
    );
    (
        (p1 - p0).length() / p0.length(),
        (l1 - l0).length() / exchanged,
        patterns,
    )
}

fn collisions(brass: MaterialId, acrylic: MaterialId) -> Vec<Collision> {
    let tilt = |deg: f64| {
        let t = deg.to_radians();
        Vector::new(t.cos(), t.sin(), 0.0)
    };
    // B at rest at the origin along x, spinning about its own axis and across it; A comes
    // down on it from above, sideways and along its axis at once
    let b = || {
        RodBuilder::new(R, L, acrylic)
            .axis(Vector::X)
            .angvel(Vector::new(40.0, 0.0, 3.0))
    };
    let gap = 2.0 * R + 2e-5;
    vec![
        Collision {
            name: "crossed cylinders at 50°, 20 mm and 12 mm off both centres",
            a: RodBuilder::new(R, L, brass)
                .translation(Vector::new(0.02, 0.0, gap) - tilt(50.0) * 0.012)
                .axis(tilt(50.0))
                .linvel(Vector::new(0.3, -0.2, -0.5))
                .angvel(Vector::new(0.0, 5.0, -8.0)),
            b: b(),
            pattern: ContactPattern::InclinedCylinders,
        },
        Collision {
            name: "cap on cylinder, end-on 14 mm off B's centre and 1 mm off its axis",
            a: RodBuilder::new(R, L, brass)
                .translation(Vector::new(0.025, 0.001, 0.5 * L + gap))
                .axis(Vector::new(0.2, 0.0, 1.0).normalize())
                .linvel(Vector::new(0.2, 0.1, -0.5))
                .angvel(Vector::new(2.0, -3.0, 10.0)),
            b: b(),
            pattern: ContactPattern::CapCylinder,
        },
        Collision {
            name: "near-parallel cylinders (0.1° skew), 30 mm apart along the axis",
            a: RodBuilder::new(R, L, brass)
                .translation(Vector::new(0.03, 0.0, gap))
                .axis(tilt(0.1))
                .linvel(Vector::new(0.2, 0.1, -0.3))
                .angvel(Vector::new(0.0, 0.0, 1.0)),
            b: b(),
            pattern: ContactPattern::ParallelCylinders,
        },
        Collision {
            name: "cap on cap, ends meeting 1 mm off axis",
            a: RodBuilder::new(R, L, brass)
                .translation(
                    Vector::new(0.5 * L + 2.0 * R + 2e-5, 0.0, 1e-3)
                        + Vector::new(1.0, 0.0, 0.1).normalize() * (0.5 * L),
                )
                .axis(Vector::new(1.0, 0.0, 0.1).normalize())
                .linvel(Vector::new(-0.5, 0.05, 0.0))
                .angvel(Vector::new(5.0, 0.0, 2.0)),
            b: b(),
            pattern: ContactPattern::CapCap,
        },
    ]
}

#[test]
fn oblique_off_centre_collisions_keep_linear_and_angular_momentum() {
    let materials = MaterialSet::paper();
    let (brass, acrylic) = (
        materials.id("brass").unwrap(),
        materials.id("acrylic").unwrap(),
    );
    let laws = [
        ("Mindlin", PairProperties::new(0.3, 0.6)),
        (
            "Coulomb (eq 7)",
            PairProperties {
                tangential: TangentialModel::Coulomb,
                ..PairProperties::new(0.3, 0.6)
            },
        ),
        (
            "Mindlin with rolling resistance",
            PairProperties {
                rolling_friction: 0.05,
                ..PairProperties::new(0.3, 0.6)
            },
        ),
    ];
    for (law, props) in laws {
        for c in collisions(brass, acrylic) {
            let (name, pattern) = (c.name, c.pattern);
            let (dp, dl, seen) = collide(c, props);
            println!("{law}, {name}: |Δp|/|p| = {dp:.1e}, |ΔL|/L exchanged = {dl:.1e}, {seen:?}");
            assert!(
                seen.contains(&pattern),
                "{law}, {name}: never the intended {pattern:?} (saw {seen:?})"
            );
            assert!(dp < 1e-12, "{law}, {name}: linear momentum off by {dp:e}");
            assert!(dl < 1e-6, "{law}, {name}: angular momentum off by {dl:e}");
        }
    }
}
