//! The impact log against Hertz and free fall: a ball dropped on a floor logs every bounce,
//! at the speed of free fall, rebounding at e times it, lasting Hertz's contact time with
//! Hertz's peak force and overlap; a rod resting on the floor is one contact from start to
//! end, still open; bodies apart leave nothing.

mod common;
use common::*;
use rapier_rods::contact::TangentialModel;
use rapier_rods::impacts::Partner;
use rapier_rods::prelude::*;
use rapier_rods::{Impact, ImpactLog};

const G: f64 = 9.81;

fn floor_world(restitution: f64) -> (RodWorld, MaterialId) {
    let mut materials = MaterialSet::paper();
    materials
        .set_default_pair(PairProperties {
            tangential: TangentialModel::Coulomb,
            ..PairProperties::new(0.0, restitution)
        })
        .unwrap();
    let (brass, abs) = (materials.id("brass").unwrap(), materials.id("abs").unwrap());
    let mut w = RodWorld::new(materials);
    w.set_gravity(Vector::new(0.0, 0.0, -G)).unwrap();
    w.insert_wall(WallBuilder::plane(Vector::ZERO, Vector::Z, abs))
        .unwrap();
    (w, brass)
}

/// Runs for `duration` (s), logging every step.
fn logged(w: &mut RodWorld, duration: f64) -> Vec<Impact> {
    let mut log = ImpactLog::new();
    let end = w.time() + duration;
    while w.time() < end {
        w.step();
        log.record(w.contact_time(), w.time_step(), w.contacts());
    }
    log.into_impacts()
}

/// A brass ball (L = 0) of radius R dropped from `height` (m, its bottom above the floor).
fn dropped_ball(restitution: f64, height: f64, duration: f64) -> (Vec<Impact>, f64) {
    let (mut w, brass) = floor_world(restitution);
    let ball = w
        .insert_rod(RodBuilder::new(R, 0.0, brass).translation(Vector::new(0.0, 0.0, R + height)))
        .unwrap();
    w.use_auto_time_step().unwrap();
    let m = w.rod_body(ball).mass();
    (logged(&mut w, duration), m)
}

#[test]
fn an_elastic_bounce_lasts_hertz_time_with_hertz_peaks() {
    let h = 0.01;
    let (impacts, m) = dropped_ball(1.0, h, 0.1);
    let first = impacts.first().expect("no impact");
    let v = (2.0 * G * h).sqrt();
    assert!(
        rel(first.impact_speed, v) < 1e-3,
        "{first:?}, free fall {v} m/s"
    );
    assert!(rel(first.start, (2.0 * h / G).sqrt()) < 1e-3, "{first:?}");
    assert_eq!(first.other, Partner::Wall(0));
    assert!(
        first.ended && first.patterns.to_string() == "cap_wall",
        "{first:?}"
    );
    // Hertz (Johnson 1985, §11.1): sphere on a flat, k = 4/3 E* sqrt(R)
    let e_star = 1.0 / ((1.0 - 0.35f64.powi(2)) / 103e9 + (1.0 - 0.35f64.powi(2)) / 2.65e9);
    let k = 4.0 / 3.0 * e_star * R.sqrt();
    let overlap = (1.25 * m * v * v / k).powf(0.4);
    let force = k * overlap.powf(1.5);
    let time = 2.9432 * overlap / v;
    assert!(
        rel(first.peak_overlap, overlap) < 0.01,
        "{first:?}, Hertz {overlap} m"
    );
    assert!(
        rel(first.peak_normal_force, force) < 0.02,
        "{first:?}, Hertz {force} N"
    );
    assert!(
        rel(first.duration, time) < 0.05,
        "{first:?}, Hertz {time} s"
    );
    assert!(rel(first.rebound_speed, v) < 0.01, "{first:?}");
}

#[test]
fn every_bounce_is_logged_at_free_fall_speed_and_rebounds_at_e() {
    let (e, h) = (0.6, 0.01);
    let (impacts, _) = dropped_ball(e, h, 0.2);
    // the first lands after falling h; each rebound flies 2 v/g and lands at its own speed
    let (mut v, mut t) = ((2.0 * G * h).sqrt(), (2.0 * h / G).sqrt());
    let mut count = 0;
    while t < 0.2 - 1e-3 {
        let impact = impacts
            .get(count)
            .unwrap_or_else(|| panic!("bounce {count} at {t} s missing: {impacts:?}"));
        assert!(
            rel(impact.impact_speed, v) < 0.01,
            "bounce {count}: {impact:?}, v {v}"
        );
        assert!(
            (impact.start - t).abs() < 2e-5,
            "bounce {count}: {impact:?}, t {t}"
        );
        // Newton's e, where gravity over the contact (g t_c) is below 1% of the speed
        if G * impact.duration < 0.01 * v {
            assert!(
                rel(impact.rebound_speed, e * impact.impact_speed) < 0.01,
                "bounce {count}: {impact:?}"
            );
        }
        v = impact.rebound_speed;
        t = impact.end + 2.0 * v / G;
        count += 1;
    }
    assert!(count >= 4, "only {count} bounces expected");
    assert_eq!(impacts.len(), count, "{impacts:?}");
}

#[test]
fn a_resting_rod_is_one_open_contact_and_bodies_apart_leave_nothing() {
    let (mut w, brass) = floor_world(0.6);
    w.insert_rod(
        RodBuilder::new(R, L, brass)
            .axis(Vector::X)
            .translation(Vector::new(0.0, 0.0, R)),
    )
    .unwrap();
    // a second rod far above, never touching anything within the run
    w.insert_rod(
        RodBuilder::new(R, L, brass)
            .axis(Vector::Y)
            .translation(Vector::new(0.0, 0.0, 1.0)),
    )
    .unwrap();
    w.use_auto_time_step().unwrap();
    let steps = 2000;
    let mut log = ImpactLog::new();
    for _ in 0..steps {
        w.step();
        log.record(w.contact_time(), w.time_step(), w.contacts());
    }
    assert!(log.finished().is_empty(), "{:?}", log.finished());
    let impacts = log.into_impacts();
    assert_eq!(impacts.len(), 1, "{impacts:?}");
    let rest = impacts[0];
    assert_eq!(
        (rest.rod, rest.other, rest.ended),
        (0, Partner::Wall(0), false)
    );
    // it starts touching at zero overlap, so its contact begins at the second step
    assert!(rest.steps + 1 >= steps && !rest.ended, "{rest:?}");
    assert!(
        rest.patterns.contains(ContactPattern::CylinderWall),
        "{rest:?}"
    );
}

/// One step's record of a contact of rod `rod1` with `other`, pushing with `normal_force` (N).
fn record(rod1: u32, other: ContactOther, normal_force: f64) -> ContactRecord {
    let zero = Vector::ZERO;
    ContactRecord {
        collider1: ColliderHandle::invalid(),
        collider2: ColliderHandle::invalid(),
        body1: RigidBodyHandle::invalid(),
        body2: None,
        rod1,
        other,
        age: 0,
        forces: rapier_rods::contact::ContactForces {
            pattern: ContactPattern::CapCap,
            normal: Vector::Z,
            overlap: 1e-6,
            contact_length: 0.0,
            point: zero,
            normal_force,
            line_force: 0.0,
            tangential_force: zero,
            rolling_torque: zero,
            force: Vector::Z * normal_force,
            torque1: zero,
            torque2: zero,
            approach_speed: 0.0,
            normal_mass: 1.0,
            elastic_energy: 0.0,
            tangential_energy: 0.0,
            rolling_energy: 0.0,
            normal_dissipation: 0.0,
            tangential_dissipation: 0.0,
            tangential_power: 0.0,
            rolling_power: 0.0,
        },
    }
}

#[test]
fn pairs_that_change_places_in_a_step_s_list_keep_their_own_records() {
    // The log finds a lasting pair's record from its place in the last step's list; pairs that
    // swap places, one that leaves and one that comes back must each still get only their own
    // steps and forces. Expected values by hand from the four steps below.
    let rods = ContactOther::Rod(1);
    let wall = ContactOther::Wall(0, rapier_rods::wall::Feature::Face(2));
    let edge = ContactOther::Wall(0, rapier_rods::wall::Feature::Edge(5));
    let dt = 1e-3;
    let steps = [
        vec![record(0, rods, 1.0), record(2, wall, 5.0)],
        // swapped, and the wall pair touches with a second feature of the same wall
        vec![
            record(2, wall, 7.0),
            record(2, edge, 1.5),
            record(0, rods, 2.0),
        ],
        vec![record(0, rods, 3.0)],
        vec![record(2, wall, 4.0), record(0, rods, 0.5)],
    ];
    let mut log = ImpactLog::new();
    for (k, contacts) in steps.iter().enumerate() {
        log.record(k as f64 * dt, dt, contacts);
    }
    let impacts = log.into_impacts();
    let find = |rod: u32, other: Partner, start: f64| {
        impacts
            .iter()
            .find(|i| i.rod == rod && i.other == other && i.start == start)
            .unwrap_or_else(|| panic!("no record of rod {rod} with {other} from {start}"))
    };
    let pair = find(0, Partner::Rod(1), 0.0);
    assert_eq!((pair.steps, pair.ended), (4, false));
    assert_eq!((pair.peak_normal_force, pair.peak_time), (3.0, 2.0 * dt));
    // the face and the edge of one wall are one contact of the rod with the wall: 8.5 N
    let first = find(2, Partner::Wall(0), 0.0);
    assert_eq!((first.steps, first.ended, first.end), (2, true, dt));
    assert_eq!((first.peak_normal_force, first.peak_time), (8.5, dt));
    let again = find(2, Partner::Wall(0), 3.0 * dt);
    assert_eq!(
        (again.steps, again.ended, again.peak_normal_force),
        (1, false, 4.0)
    );
    assert_eq!(impacts.len(), 3);
}
