//! The energy ledger against physics: a Hertz impact dissipates ½ m v² (1 - e²) (centred and
//! off-centre, with the effective mass at the contact point), sliding friction takes μ N per
//! metre slid, rolling resistance μ_r N per metre rolled, a moving wall's work is its force
//! times its travel; the balance of a tumbling, rubbing rod closes and its error shrinks
//! with the step; rods inserted and removed keep the books. (The paper's chute: in
//! `tests/outputs.rs`.)

mod common;
use common::*;
use rapier_rods::contact::TangentialModel;
use rapier_rods::prelude::*;
use rapier_rods::EnergyBalance;

const G: f64 = 9.81;

/// A world whose pairs all have these properties, gravity `g` (m/s², along -z), and an ABS
/// floor z = 0; returns the world and the brass material.
fn floor_world(props: PairProperties, g: f64) -> (RodWorld, MaterialId) {
    let mut materials = MaterialSet::paper();
    materials.set_default_pair(props).unwrap();
    let (brass, abs) = (materials.id("brass").unwrap(), materials.id("abs").unwrap());
    let mut w = RodWorld::new(materials);
    w.set_gravity(Vector::new(0.0, 0.0, -g)).unwrap();
    w.insert_wall(WallBuilder::plane(Vector::ZERO, Vector::Z, abs))
        .unwrap();
    (w, brass)
}

fn props(friction: f64, restitution: f64, tangential: TangentialModel) -> PairProperties {
    PairProperties {
        tangential,
        ..PairProperties::new(friction, restitution)
    }
}

/// Steps until the world has had contacts and has none left (or `max_steps`); returns the
/// balance after the last contact and the largest drift of its total on the way (within a
/// contact the balance is off by `O((ω Δt)²)` of the spring's energy, ω the contact's
/// frequency: the leapfrog's kinetic energy is exact only at the ends of a force).
fn through_impact(w: &mut RodWorld, max_steps: usize) -> (EnergyBalance, f64) {
    let start = w.energy().total();
    let (mut touched, mut drift) = (false, 0.0f64);
    for _ in 0..max_steps {
        w.step();
        drift = drift.max((w.energy().total() - start).abs());
        if !w.contacts().is_empty() {
            touched = true;
        } else if touched {
            return (w.energy(), drift);
        }
    }
    panic!("the impact did not end in {max_steps} steps");
}

/// A sphere (L = 0: cap on wall, eq 9) hitting the floor head-on at 0.5 m/s without
/// gravity or friction, at `factor` times the automatic step: the energy the normal dashpot
/// took, ½ m v² (1 - e²), and the balance's error after the impact, each over ½ m v².
fn centred_impact(e: f64, factor: f64) -> (f64, f64, f64) {
    let (mut w, brass) = floor_world(props(0.0, e, TangentialModel::Coulomb), 0.0);
    let v = 0.5;
    let ball = w
        .insert_rod(
            RodBuilder::new(R, 0.0, brass)
                .translation(Vector::new(0.0, 0.0, R + 1e-6))
                .linvel(Vector::new(0.0, 0.0, -v)),
        )
        .unwrap();
    let dt = w.use_auto_time_step().unwrap();
    w.set_time_step(dt * factor).unwrap();
    let scale = 0.5 * w.rod_body(ball).mass() * v * v;
    let (b, drift) = through_impact(&mut w, 1_000_000);
    assert!(
        drift < 1e-2 * scale,
        "e = {e}: drift {drift} J within the impact"
    );
    assert!(b.friction.abs() < 1e-12 * scale, "{b:?}");
    (
        b.normal_damping / scale,
        1.0 - e * e,
        b.total().abs() / scale,
    )
}

#[test]
fn a_centred_hertz_impact_dissipates_half_m_v2_one_minus_e2() {
    for e in [0.3, 0.6, 0.9] {
        let (dissipated, expected, closure) = centred_impact(e, 1.0);
        assert!(
            rel(dissipated, expected) < 0.01,
            "e = {e}: dissipated {dissipated} of ½ m v², 1 - e² = {expected}"
        );
        // measured 3.6e-3, 2.2e-3, 8e-4 at about 40 steps a contact
        assert!(
            closure < 5e-3,
            "e = {e}: the balance is off by {closure} of ½ m v²"
        );
    }
    // and the error is the step's: a quarter of it at half the step
    let (_, _, coarse) = centred_impact(0.3, 1.0);
    let (_, _, fine) = centred_impact(0.3, 0.5);
    assert!(
        fine < 0.3 * coarse,
        "closing error {coarse} at Δt, {fine} at Δt/2"
    );
}

#[test]
fn an_off_centre_impact_dissipates_with_the_mass_at_the_contact_point() {
    let e = 0.6;
    let (mut w, brass) = floor_world(props(0.0, e, TangentialModel::Coulomb), 0.0);
    let (v, tilt) = (0.3, 30f64.to_radians());
    let axis = Vector::new(tilt.sin(), 0.0, tilt.cos());
    let h = 0.5 * L;
    // lowest point of the lower cap 1 µm above the floor
    let centre = Vector::new(0.0, 0.0, h * tilt.cos() + R + 1e-6);
    let rod = w
        .insert_rod(
            RodBuilder::new(R, L, brass)
                .axis(axis)
                .translation(centre)
                .linvel(Vector::new(0.0, 0.0, -v)),
        )
        .unwrap();
    w.use_auto_time_step().unwrap();
    let rb = w.rod_body(rod);
    let m = rb.mass();
    let (ix, _) = RodShape {
        radius: R,
        length: L,
    }
    .principal_inertia(Material::BRASS.density);
    // rigid-body impact theory (frictionless, Newton's e at the contact point): the lever
    // of the normal z about the centre is h sin(tilt), about an axis across the rod
    let lever = h * tilt.sin();
    let m_eff = 1.0 / (1.0 / m + lever * lever / ix);
    let (b, drift) = through_impact(&mut w, 2_000_000);
    let expected = 0.5 * m_eff * v * v * (1.0 - e * e);
    assert!(
        rel(b.normal_damping, expected) < 0.02,
        "dissipated {} J, ½ m_eff v² (1 - e²) = {expected} J (m_eff {m_eff} kg of {m})",
        b.normal_damping
    );
    assert!(
        b.rotational > 0.0,
        "the rod should spin after an off-centre impact"
    );
    assert!(drift < 1e-3 * 0.5 * m * v * v, "drift {drift} J");
}

/// A rod lying along x, sliding along its axis at `v` until friction stops it: the distance
/// slid and the balance then.
fn slide(tangential: TangentialModel, v: f64) -> (f64, EnergyBalance, f64) {
    let mu = 0.3;
    let (mut w, brass) = floor_world(props(mu, 0.6, tangential), G);
    let (m, k) = (brass_rod_mass(), brass_on_abs_line_stiffness());
    let rod = w
        .insert_rod(
            RodBuilder::new(R, L, brass)
                .axis(Vector::X)
                .translation(Vector::new(0.0, 0.0, R - m * G / k))
                .linvel(Vector::new(v, 0.0, 0.0)),
        )
        .unwrap();
    w.use_auto_time_step().unwrap();
    let stop = v / (mu * G);
    w.advance(1.5 * stop).unwrap();
    let slid = w.rod_body(rod).translation().x;
    (slid, w.energy(), m)
}

#[test]
fn sliding_friction_takes_mu_n_per_metre_slid() {
    for model in [TangentialModel::Coulomb, TangentialModel::Mindlin] {
        let v = 0.3;
        let (slid, b, m) = slide(model, v);
        // Coulomb's work, μ N times the distance (N = m g on a level floor)
        let expected = 0.3 * m * G * slid;
        assert!(
            rel(b.friction, expected) < 0.01,
            "{model:?}: friction took {} J over {slid} m, μ N s = {expected} J",
            b.friction
        );
        // and the rod's kinetic energy went there
        assert!(rel(b.friction, 0.5 * m * v * v) < 0.01, "{model:?}: {b:?}");
    }
}

#[test]
fn rolling_resistance_takes_mu_r_n_per_metre_rolled() {
    let mu_r = 0.2;
    let properties = PairProperties {
        rolling_friction: mu_r,
        ..props(0.5, 0.6, TangentialModel::Mindlin)
    };
    let (mut w, brass) = floor_world(properties, G);
    let v = 0.1;
    // across the direction of motion, rolling without slipping: ω R = v
    let rod = w
        .insert_rod(
            RodBuilder::new(R, L, brass)
                .axis(Vector::Y)
                .translation(Vector::new(0.0, 0.0, R))
                .linvel(Vector::new(v, 0.0, 0.0))
                .angvel(Vector::new(0.0, v / R, 0.0)),
        )
        .unwrap();
    w.use_auto_time_step().unwrap();
    let start = w.energy();
    w.advance(0.1).unwrap();
    let rb = w.rod_body(rod);
    assert!(
        rb.linvel().length() < 1e-3 * v,
        "still rolling: {:?}",
        rb.linvel()
    );
    let rolled = rb.translation().x;
    let m = rb.mass();
    // Ai et al.'s plastic limit μ_r R N times the angle rolled, Δx / R
    let expected = mu_r * m * G * rolled;
    let b = w.energy();
    assert!(
        rel(b.rolling_resistance, expected) < 0.02,
        "rolling resistance took {} J over {rolled} m, μ_r N Δx = {expected} J",
        b.rolling_resistance
    );
    assert!(
        b.friction.abs() < 0.02 * b.rolling_resistance,
        "rolling without slipping, yet friction took {} J",
        b.friction
    );
    let lost = start.kinetic() - b.kinetic();
    assert!(rel(b.dissipated(), lost) < 0.01, "{b:?}");
}

/// Registers a floor z = 0 of `material` on a kinematic body rising at `speed` (m/s).
fn rising_floor(w: &mut RodWorld, speed: f64, material: MaterialId) {
    let p = &mut w.physics;
    let body = p
        .bodies
        .insert(RigidBodyBuilder::kinematic_velocity_based().linvel(Vector::new(0.0, 0.0, speed)));
    let collider = p.colliders.insert_with_parent(
        ColliderBuilder::new(SharedShape::halfspace(Vector::Z)),
        body,
        &mut p.bodies,
    );
    w.dem
        .register_wall(collider, &p.bodies, &mut p.colliders, material)
        .unwrap();
}

#[test]
fn a_rising_wall_does_its_force_times_its_travel() {
    let materials = MaterialSet::paper();
    let (brass, abs) = (materials.id("brass").unwrap(), materials.id("abs").unwrap());
    let mut w = RodWorld::new(materials);
    let lift = 0.05; // m/s
    rising_floor(&mut w, lift, abs);
    let rod = w
        .insert_rod(
            RodBuilder::new(R, L, brass)
                .axis(Vector::X)
                .translation(Vector::new(0.0, 0.0, R)),
        )
        .unwrap();
    w.use_auto_time_step().unwrap();
    w.advance(0.05).unwrap();
    let start = (w.energy(), w.rod_body(rod).translation().z);
    w.advance(0.05).unwrap();
    let b = w.energy();
    let m = w.rod_body(rod).mass();
    let risen = w.rod_body(rod).translation().z - start.1;
    // riding along at the wall's speed: the wall carries the weight over its travel
    let expected = m * G * risen;
    assert!(
        rel(b.wall_work - start.0.wall_work, expected) < 0.01,
        "the wall did {} J while lifting the rod {risen} m, m g Δz = {expected} J",
        b.wall_work - start.0.wall_work
    );
    assert!(rel(risen, lift * 0.05) < 0.01, "rose {risen} m");
    assert!(
        (b.total() - start.0.total()).abs() < 1e-3 * expected,
        "{b:?}"
    );
}

/// A rod dropped tilted and spinning onto the floor with friction, a Mindlin spring and
/// rolling resistance, for 20 ms at `factor` times the automatic step: the largest drift of
/// the balance over the largest change of any term.
fn tumbling_closure(factor: f64) -> f64 {
    let properties = PairProperties {
        rolling_friction: 0.05,
        ..props(0.3, 0.6, TangentialModel::Mindlin)
    };
    let (mut w, brass) = floor_world(properties, G);
    let tilt = 3f64.to_radians();
    w.insert_rod(
        RodBuilder::new(R, L, brass)
            .axis(Vector::new(tilt.cos(), 0.0, tilt.sin()))
            .translation(Vector::new(0.0, 0.0, 0.5 * L * tilt.sin() + R + 1e-5))
            .linvel(Vector::new(0.2, 0.05, -0.05))
            .angvel(Vector::new(0.2, -0.5, 3.0)),
    )
    .unwrap();
    let dt = w.use_auto_time_step().unwrap();
    w.set_time_step(dt * factor).unwrap();
    let first = w.energy();
    let (mut drift, mut largest) = (0.0f64, 0.0f64);
    let steps = (0.03 / (dt * factor)).round() as usize;
    let mut touched = 0;
    for _ in 0..steps {
        w.step();
        touched += usize::from(!w.contacts().is_empty());
        let b = w.energy();
        drift = drift.max((b.total() - first.total()).abs());
        for ((_, x), (_, x0)) in b.terms().iter().zip(first.terms().iter()) {
            largest = largest.max((x - x0).abs());
        }
    }
    assert!(
        touched > steps / 20,
        "the rod should rub on the floor: {touched} steps of {steps} in contact"
    );
    drift / largest
}

#[test]
fn the_balance_of_a_tumbling_rod_closes_and_converges_with_the_step() {
    // measured: 8.5e-4, 2.5e-4, 3.8e-5 of the largest term
    let errors: Vec<f64> = [1.0, 0.5, 0.25].map(tumbling_closure).to_vec();
    assert!(errors[0] < 2e-3, "closing error {errors:?}");
    assert!(
        errors[1] < 0.5 * errors[0] && errors[2] < 0.25 * errors[1],
        "closing error at Δt, Δt/2, Δt/4: {errors:?} (should shrink, at least as Δt²)"
    );
}

#[test]
fn rods_inserted_and_removed_keep_the_books() {
    let (mut w, brass) = floor_world(props(0.3, 0.6, TangentialModel::Mindlin), G);
    let falling = w
        .insert_rod(
            RodBuilder::new(R, L, brass)
                .axis(Vector::X)
                .translation(Vector::new(0.0, 0.0, 0.01))
                .angvel(Vector::new(0.0, 0.0, 2.0)),
        )
        .unwrap();
    w.use_auto_time_step().unwrap();
    let start = w.energy().total();
    w.advance(0.02).unwrap();
    // what the rod has as it goes, ½ m v² + ½ ω·I ω + m g z
    let rb = w.rod_body(falling);
    let (ix, _) = RodShape {
        radius: R,
        length: L,
    }
    .principal_inertia(Material::BRASS.density);
    let carried = 0.5 * rb.mass() * rb.linvel().length_squared()
        + 0.5 * ix * rb.angvel().length_squared()
        + rb.mass() * G * rb.translation().z;
    w.remove_rod(falling).unwrap();
    let inserted_before = w.energy().inserted;
    let (v, z) = (0.1, 0.005);
    let second = w
        .insert_rod(
            RodBuilder::new(R, L, brass)
                .axis(Vector::Y)
                .translation(Vector::new(0.0, 0.0, z))
                .linvel(Vector::new(v, 0.0, 0.0)),
        )
        .unwrap();
    let m = w.rod_body(second).mass();
    let brought = w.energy().inserted - inserted_before;
    assert!(
        rel(brought, 0.5 * m * v * v + m * G * z) < 1e-12,
        "{brought}"
    );
    w.advance(0.05).unwrap();
    let b = w.energy();
    // the leapfrog's energy of the removed rod is ½ m v·v' with velocities a step apart
    assert!(
        rel(b.removed, carried) < 1e-4,
        "removed {} J, carried {carried} J",
        b.removed
    );
    assert!(
        b.dissipated() > 0.1 * m * G * z,
        "the second rod should land: {b:?}"
    );
    assert!(
        (b.total() - start).abs() < 1e-2 * m * G * z,
        "total {} J, start {start} J",
        b.total()
    );
}

/// A rising kinematic floor (its work enters the ledger), two brass rods lying on it side by
/// side in contact, and a third dropped tilted and spinning across them, with friction, the
/// Mindlin spring and rolling resistance: every pattern's books (rod-rod and rod-wall, lines
/// and caps, springs and dashpots, a moving wall).
fn rubbing_heap(records: bool) -> RodWorld {
    let mut materials = MaterialSet::paper();
    materials
        .set_default_pair(PairProperties {
            rolling_friction: 0.05,
            ..props(0.3, 0.6, TangentialModel::Mindlin)
        })
        .unwrap();
    let (brass, abs) = (materials.id("brass").unwrap(), materials.id("abs").unwrap());
    let mut w = RodWorld::new(materials);
    w.dem.set_contact_records(records);
    w.set_gravity(Vector::new(0.0, 0.0, -G)).unwrap();
    rising_floor(&mut w, 0.02, abs);
    for y in [-1.0, 1.0] {
        w.insert_rod(
            RodBuilder::new(R, L, brass)
                .axis(Vector::X)
                .translation(Vector::new(0.0, y * (R - 1e-7), R - 1e-7)),
        )
        .unwrap();
    }
    let tilt = 5f64.to_radians();
    w.insert_rod(
        RodBuilder::new(R, L, brass)
            .axis(Vector::new(tilt.sin(), tilt.cos(), 0.0))
            .translation(Vector::new(0.01, 0.0, 3.0 * R + 2e-4))
            .linvel(Vector::new(0.05, 0.0, -0.1))
            .angvel(Vector::new(0.5, -0.3, 2.0)),
    )
    .unwrap();
    w.use_auto_time_step().unwrap();
    w
}

#[test]
fn without_contact_records_the_motion_and_the_books_are_the_same_to_the_last_bit() {
    let (mut kept, mut lean) = (rubbing_heap(true), rubbing_heap(false));
    assert!(kept.dem.keeps_contact_records() && !lean.dem.keeps_contact_records());
    // the same without records on the parallel path (with the feature `parallel`: every
    // pair from the first), whose outcomes reach the sums in a pass of their own
    let mut parallel = rubbing_heap(false);
    parallel.dem.set_parallel_pairs(0);
    let (mut rod_rod, mut rod_wall, mut springs) = (0usize, 0usize, 0.0f64);
    let mut before: Option<(f64, f64)> = None;
    let bits = |b: &EnergyBalance| b.terms().map(|(_, x)| x.to_bits());
    for step in 0..4000 {
        kept.step();
        lean.step();
        parallel.step();
        assert!(lean.contacts().is_empty(), "step {step}: records kept");
        for c in kept.contacts() {
            match c.other {
                ContactOther::Rod(_) => rod_rod += 1,
                ContactOther::Wall(..) => rod_wall += 1,
            }
        }
        let rods: Vec<RodHandle> = kept.dem.rods().map(|r| r.0).collect();
        for (i, rod) in rods.into_iter().enumerate() {
            let state = |w: &RodWorld| {
                let b = w.rod_body(rod);
                let (x, q) = (b.translation(), b.rotation());
                [x.x, x.y, x.z, q.x, q.y, q.z, q.w]
                    .into_iter()
                    .chain(b.linvel().to_array())
                    .chain(b.angvel().to_array())
                    .map(f64::to_bits)
                    .collect::<Vec<u64>>()
            };
            assert_eq!(state(&kept), state(&lean), "step {step}, rod {i}");
            assert_eq!(state(&kept), state(&parallel), "step {step}, rod {i}");
        }
        let balance = kept.energy();
        assert_eq!(
            bits(&balance),
            bits(&lean.energy()),
            "step {step}: the balances differ"
        );
        assert_eq!(
            bits(&balance),
            bits(&parallel.energy()),
            "step {step}: the parallel path's balance differs"
        );
        springs = springs.max(balance.tangential_elastic.min(balance.rolling_elastic));
        // the ledger, which no longer reads the records, against them: the normal dashpots'
        // energy grows by the trapezoid of the recorded dashpot powers over the step
        let power: f64 = kept
            .contacts()
            .iter()
            .map(|c| c.forces.normal_dissipation)
            .sum();
        if let Some((damping, last_power)) = before {
            let (grown, expected) = (
                balance.normal_damping - damping,
                0.5 * kept.time_step() * (last_power + power),
            );
            assert!(
                (grown - expected).abs() <= 1e-9 * expected.abs() + 1e-14 * damping,
                "step {step}: the dashpots took {grown} J, their recorded power {expected} J"
            );
        }
        before = Some((balance.normal_damping, power));
        assert_eq!(
            kept.elastic_energy().to_bits(),
            lean.elastic_energy().to_bits(),
            "step {step}: the stored energies differ"
        );
    }
    let books = kept.energy();
    // the heap exercised every part of the books (measured: 37 rod-rod and 682 rod-wall
    // records)
    assert!(
        rod_rod > 20 && rod_wall > 500,
        "{rod_rod} rod-rod, {rod_wall} rod-wall"
    );
    assert!(
        books.wall_work > 0.0 && books.friction > 0.0 && books.rolling_resistance > 0.0,
        "{books:?}"
    );
    assert!(
        books.normal_damping > 0.0 && springs > 0.0,
        "{books:?}, springs {springs} J"
    );
}
