//! The parallel contact stage (feature `parallel`) gives the same bits as the serial one, for
//! any number of threads: a pour of 400 rods into a box (rod-rod line and point contacts,
//! rod-wall contacts, Mindlin history and rolling springs carried between steps) stepped
//! serially and on pools of 1, 2 and 3 threads, every body's pose and velocities and every
//! contact's forces compared bit for bit after each step.
#![cfg(feature = "parallel")]

mod common;
use common::{insert_soft, open_box};
use rapier_rods::prelude::*;

const RAD: f64 = 1e-3;
const LEN: f64 = 6e-3;

/// A box of side 30 mm and 400 rods thrown into it; the material is soft (E = 10 MPa) so that
/// the step is long and they pile up within a thousand steps.
fn pour(parallel_pairs: usize) -> RodWorld {
    let mut materials = MaterialSet::new();
    let soft = insert_soft(&mut materials);
    // Mindlin is the default tangential law; rolling resistance adds the rolling springs
    let pair = PairProperties {
        rolling_friction: 0.05,
        ..PairProperties::new(0.5, 0.5)
    };
    materials.set_default_pair(pair).unwrap();
    let settings = DemSettings {
        parallel_pairs,
        ..Default::default()
    };
    let mut w = RodWorld::with_settings(materials, settings).unwrap();
    w.set_gravity(Vector::new(0.0, 0.0, -9.81)).unwrap();
    open_box(&mut w, 0.03, soft);
    // layers of 3 x 3 rods lying at assorted angles, 0.2 mm apart, every other one
    // moving up: they meet crossed, parallel and end first, and hit the walls
    let cell = LEN + 2.0 * RAD + 2e-4;
    for k in 0..400usize {
        let (ix, iy, iz) = (k % 3, (k / 3) % 3, k / 9);
        let c = Vector::new(
            (ix as f64 - 1.0) * cell,
            (iy as f64 - 1.0) * cell,
            RAD + 1e-4 + iz as f64 * (2.0 * RAD + 2e-4),
        );
        let t = k as f64 * 0.7;
        let sign = if iz % 2 == 0 { -1.0 } else { 1.0 };
        w.insert_rod(
            RodBuilder::new(RAD, LEN, soft)
                .translation(c)
                .axis(Vector::new(t.cos(), t.sin(), 0.0))
                .linvel(Vector::new(0.2 * t.sin(), 0.2 * t.cos(), sign * 0.4)),
        )
        .unwrap();
    }
    w.use_auto_time_step().unwrap();
    w
}

/// Every rod's pose and velocities, and every contact's force and torques, as bits.
fn state(w: &RodWorld) -> Vec<u64> {
    let mut bits = Vec::new();
    for (h, _, _) in w.dem.rods() {
        let b = &w.physics.bodies[h.body];
        let p = b.position();
        for v in [p.translation, b.linvel(), b.angvel()] {
            bits.extend([v.x, v.y, v.z].map(f64::to_bits));
        }
        let q = p.rotation;
        bits.extend([q.x, q.y, q.z, q.w].map(f64::to_bits));
    }
    for c in w.contacts() {
        let f = &c.forces;
        for v in [f.force, f.torque1, f.torque2, f.tangential_force] {
            bits.extend([v.x, v.y, v.z].map(f64::to_bits));
        }
    }
    bits
}

#[test]
fn the_parallel_stage_gives_the_serial_bits_for_any_thread_count() {
    let steps = 1000;
    let mut serial = pour(usize::MAX);
    let mut runs: Vec<(RodWorld, rayon::ThreadPool)> = [1, 2, 3]
        .into_iter()
        .map(|threads| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            (pour(0), pool)
        })
        .collect();
    let (mut rod_steps, mut wall_steps) = (0usize, 0usize);
    for step in 0..steps {
        serial.step();
        let expected = state(&serial);
        for (k, (world, pool)) in runs.iter_mut().enumerate() {
            pool.install(|| world.step());
            assert!(
                state(world) == expected,
                "step {step}: the parallel stage on {} threads differs from the serial one",
                k + 1
            );
        }
        let rods = serial
            .contacts()
            .iter()
            .filter(|c| matches!(c.other, ContactOther::Rod(_)))
            .count();
        rod_steps += rods;
        wall_steps += serial.contacts().len() - rods;
    }
    // the comparison means something only if the rods touched, each other and the walls
    assert!(
        rod_steps > 10_000 && wall_steps > 500,
        "too few contacts to compare: {rod_steps} rod-rod and {wall_steps} rod-wall contact-steps"
    );
}
