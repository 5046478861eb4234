//! World snapshots: a world saved at step N, written to JSON, read back and loaded, steps on
//! exactly as the world that never stopped (every body's pose and velocity, and every
//! contact's forces, equal to the bit), in a scene whose contacts keep a history (Mindlin
//! tangential springs, a rolling spring) across the save; the history matters (dropping it
//! changes the run); other formats and versions are refused.

mod common;
use common::*;
use rapier_rods::contact::{ContactState, TangentialModel};
use rapier_rods::prelude::*;
use rapier_rods::{SnapshotError, WorldSnapshot, WORLD_SNAPSHOT_VERSION};

/// Rods on a 25° slope with Mindlin friction (sticking and slipping), one crossing another
/// (a rod-rod contact with history), one against a box, rolling friction with the slope.
fn incline() -> RodWorld {
    let mut materials = MaterialSet::paper();
    materials
        .set_default_pair(PairProperties {
            friction: 0.4,
            restitution: 0.5,
            tangential: TangentialModel::Mindlin,
            rolling_friction: 0.05,
            rolling_damping: 0.3,
        })
        .unwrap();
    let brass = materials.id("brass").unwrap();
    let abs = materials.id("abs").unwrap();
    let mut w = RodWorld::new(materials);
    let a = 25f64.to_radians();
    w.set_gravity(Vector::new(9.81 * a.sin(), 0.0, -9.81 * a.cos()))
        .unwrap();
    w.insert_wall(WallBuilder::plane(Vector::ZERO, Vector::Z, abs))
        .unwrap();
    w.insert_wall(WallBuilder::cuboid(
        Vector::new(0.01, 0.2, 0.02),
        Pose::from_translation(Vector::new(0.16, 0.0, 0.02)),
        abs,
    ))
    .unwrap();
    let rod = |x: f64, y: f64, z: f64, axis: Vector| {
        RodBuilder::new(R, L, brass)
            .translation(Vector::new(x, y, z))
            .axis(axis)
    };
    w.insert_rod(rod(0.0, 0.0, R, Vector::Y)).unwrap();
    // crossing the first at 60°, resting on it
    w.insert_rod(rod(0.0, 0.0, 3.0 * R, Vector::new(0.5, 0.866, 0.0)))
        .unwrap();
    // down the slope, rolling into the box
    w.insert_rod(rod(0.1, 0.0, R, Vector::Y).linvel(Vector::new(0.2, 0.0, 0.0)))
        .unwrap();
    // along the slope: slides
    w.insert_rod(rod(0.05, 0.12, R, Vector::X)).unwrap();
    w.use_auto_time_step().unwrap();
    w
}

/// Every number the next step depends on, as bits: poses, velocities, and the contacts'
/// forces and points.
fn fingerprint(w: &RodWorld) -> Vec<u64> {
    let mut bits = Vec::new();
    for (h, _, _) in w.dem.present_rods() {
        let rb = w.rod_body(h);
        let q = rb.rotation();
        for v in [rb.translation(), rb.linvel(), rb.angvel()] {
            bits.extend(v.to_array().map(f64::to_bits));
        }
        bits.extend([q.x, q.y, q.z, q.w].map(f64::to_bits));
    }
    for c in w.contacts() {
        let f = &c.forces;
        for v in [f.force, f.torque1, f.torque2, f.point, f.tangential_force] {
            bits.extend(v.to_array().map(f64::to_bits));
        }
        bits.push(u64::from(c.age));
    }
    bits
}

fn through_json(s: &WorldSnapshot) -> WorldSnapshot {
    let text = serde_json::to_string(s).unwrap();
    serde_json::from_str(&text).unwrap()
}

#[test]
fn a_loaded_world_steps_on_bit_for_bit() {
    let (saved_at, more) = (3000, 3000);
    let mut straight = incline();
    let mut first = incline();
    for _ in 0..saved_at {
        straight.step();
        first.step();
    }
    let snapshot = through_json(&first.save().unwrap());
    // the contacts at the save carry a history that enters the next force
    let loaded_springs = snapshot
        .rod_contacts
        .iter()
        .map(|c| c.state)
        .chain(snapshot.wall_contacts.iter().map(|c| c.state))
        .filter(|s| s.tangential_force != Vector::ZERO)
        .count();
    assert!(
        loaded_springs >= 3 && !snapshot.rod_contacts.is_empty(),
        "{snapshot:?}"
    );
    assert!(snapshot
        .wall_contacts
        .iter()
        .any(|c| c.state.rolling_torque != Vector::ZERO));
    let mut resumed = RodWorld::load(&snapshot).unwrap();
    assert_eq!(resumed.time(), straight.time());
    assert_eq!(resumed.steps(), saved_at);
    for k in 0..more {
        straight.step();
        resumed.step();
        assert_eq!(
            fingerprint(&straight),
            fingerprint(&resumed),
            "step {} after the save",
            k + 1
        );
    }
    assert!(straight.contacts().len() >= 4, "{:?}", straight.contacts());
    // and a second save of the resumed world equals that of the straight one
    assert_eq!(straight.save().unwrap(), resumed.save().unwrap());
}

#[test]
fn without_the_contact_history_the_run_differs() {
    let mut straight = incline();
    for _ in 0..3000 {
        straight.step();
    }
    let mut snapshot = straight.save().unwrap();
    snapshot.wall_contacts.clear();
    snapshot.rod_contacts.clear();
    let mut forgetful = RodWorld::load(&snapshot).unwrap();
    straight.step();
    forgetful.step();
    assert_ne!(fingerprint(&straight), fingerprint(&forgetful));
}

#[test]
fn other_versions_formats_and_stock_contacts_are_refused() {
    let w = incline();
    let mut s = w.save().unwrap();
    s.version = WORLD_SNAPSHOT_VERSION + 1;
    let e = RodWorld::load(&s).err().unwrap();
    assert_eq!(
        e,
        SnapshotError::Version {
            found: WORLD_SNAPSHOT_VERSION + 1
        }
    );
    let expected = format!("reads version {WORLD_SNAPSHOT_VERSION} only");
    assert!(e.to_string().contains(&expected), "{e}");
    let mut s = w.save().unwrap();
    s.format = "something else".into();
    assert!(matches!(
        RodWorld::load(&s),
        Err(SnapshotError::Format { .. })
    ));
    let mut s = w.save().unwrap();
    s.rod_contacts
        .push(rapier_rods::snapshot::RodContactSnapshot {
            i: 2,
            j: 99,
            state: ContactState::default(),
        });
    let e = RodWorld::load(&s).err().unwrap().to_string();
    assert!(e.contains("rod_contacts[0]"), "{e}");
    // a kind of rod the run expects, of no size: named by the snapshot's field
    let mut s = w.save().unwrap();
    s.expected_rods
        .push(rapier_rods::snapshot::ExpectedRodSnapshot {
            radius: -1.0,
            length: 0.01,
            material: 0,
        });
    let e = RodWorld::load(&s).err().unwrap().to_string();
    assert!(
        e.contains("expected_rods[0]") && e.contains("shape).radius = -1"),
        "{e}"
    );
    let mut stock = incline();
    stock.use_stock_contacts();
    assert_eq!(stock.save().err(), Some(SnapshotError::StockContacts));
}
