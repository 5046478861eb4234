//! An ordinary rapier app (its own sets and pipeline, a few stock cuboids on a floor) that
//! gains rods in a few lines. The cuboids keep rapier's contacts; the rods touch the floor and
//! each other with the paper's laws (one lying, one dropped on it, one across it, one on its
//! end), and the example prints the contact patterns they met over the run.
//!
//! `cargo run --release --example embed`

use rapier_rods::prelude::*;

fn main() -> Result<(), DemError> {
    // --- the existing app ---
    let mut bodies = RigidBodySet::new();
    let mut colliders = ColliderSet::new();
    let floor = bodies.insert(RigidBodyBuilder::fixed());
    let floor_collider = colliders.insert_with_parent(
        ColliderBuilder::cuboid(0.5, 0.5, 0.05).translation(Vector::new(0.0, 0.0, -0.05)),
        floor,
        &mut bodies,
    );
    let mut boxes = Vec::new();
    for i in 0..3 {
        let b = bodies.insert(RigidBodyBuilder::dynamic().translation(Vector::new(
            -0.2 + 0.2 * i as f64,
            0.2,
            0.03,
        )));
        colliders.insert_with_parent(
            ColliderBuilder::cuboid(0.03, 0.03, 0.03).density(1000.0),
            b,
            &mut bodies,
        );
        boxes.push(b);
    }
    let mut params = IntegrationParameters::default();
    let mut pipeline = PhysicsPipeline::new();
    let mut islands = IslandManager::new();
    let mut broad_phase = DefaultBroadPhase::default();
    let mut narrow_phase = NarrowPhase::new();
    let (mut impulse_joints, mut multibody_joints) =
        (ImpulseJointSet::new(), MultibodyJointSet::new());
    let (mut soft_bodies, mut ccd) = (SoftBodySet::new(), CCDSolver::new());
    let gravity = Vector::new(0.0, 0.0, -9.81);

    // --- rods, in a few lines ---
    let mut dem = DemPipeline::new(MaterialSet::paper());
    let (brass, abs) = (
        dem.materials().id("brass").unwrap(),
        dem.materials().id("abs").unwrap(),
    );
    dem.register_wall(floor_collider, &bodies, &mut colliders, abs)?; // the floor is ABS to the rods

    // one rod lying on the floor, one dropped on it off-centre (parallel, it rolls off), one
    // across it (crossed cylinders) and one falling on its end (cap on the floor)
    let r = 1.98e-3;
    let placed = [
        (Vector::X, Vector::new(0.0, -0.1, r + 1e-4)),
        (Vector::X, Vector::new(0.01, -0.1 + 0.5 * r, 3.0 * r + 1e-3)),
        (Vector::Y, Vector::new(0.03, -0.1, 5.0 * r + 2e-3)),
        (
            Vector::new(1.0, 0.0, 1.0).normalize(),
            Vector::new(-0.1, -0.1, 0.05),
        ),
    ];
    for (axis, at) in placed {
        let rod = RodBuilder::new(r, 117.04e-3, brass)
            .axis(axis)
            .translation(at);
        dem.insert_rod(rod, &mut bodies, &mut colliders)?;
    }
    let dt = dem.time_step_report().time_step; // set by the stiffest contact
    dem.configure(&mut params, dt)?;

    // --- the app's loop, with one extra call before rapier's step ---
    let steps = (0.08 / dt).ceil() as u64; // 80 ms
    let start = std::time::Instant::now();
    // the steps each contact pattern was seen in, over the run
    let mut seen = std::collections::BTreeMap::new();
    for _ in 0..steps {
        dem.apply_forces(&params, &mut bodies, &mut colliders, &narrow_phase);
        for c in dem.contacts() {
            *seen.entry(c.pattern().name()).or_insert(0u64) += 1;
        }
        pipeline.step(
            gravity,
            &params,
            &mut islands,
            &mut broad_phase,
            &mut narrow_phase,
            &mut bodies,
            &mut colliders,
            &mut impulse_joints,
            &mut multibody_joints,
            &mut soft_bodies,
            &mut ccd,
            &(), // the DEM's pairs never reach rapier (DEM_GROUP); no hooks needed
            &(),
        );
    }
    println!(
        "{} steps of {:.3e} s in {:.2} s",
        steps,
        params.dt,
        start.elapsed().as_secs_f64()
    );
    for (i, b) in boxes.iter().enumerate() {
        println!(
            "box {i}: z = {:.5} m (stock rapier contact, half height 0.03 m)",
            bodies[*b].translation().z
        );
    }
    for (h, _, _) in dem.rods() {
        let t = bodies[h.body].translation();
        println!(
            "rod {}: z = {:.6} m, speed {:.2e} m/s",
            h.index,
            t.z,
            bodies[h.body].linvel().length()
        );
    }
    println!("DEM contact-steps by pattern over the run: {seen:?}");
    Ok(())
}
