//! The plugin inside an app that owns its sets: rapier's contacts are off for DEM pairs and on
//! for everything else. Under the neighbour list rapier makes no DEM pair at all (collision
//! groups); under the narrow-phase path the pair exists, without a manifold (the hooks).

mod common;
use common::*;
use rapier_rods::prelude::*;

#[test]
fn dem_pairs_have_no_rapier_contacts_and_stock_pairs_keep_theirs() {
    for source in [CandidateSource::NeighborList, CandidateSource::NarrowPhase] {
        dem_and_stock_pairs(source);
    }
}

fn dem_and_stock_pairs(source: CandidateSource) {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, 0.0, -9.81);
    let (floor, floor_collider) = world.insert(
        RigidBodyBuilder::fixed(),
        ColliderBuilder::cuboid(0.5, 0.5, 0.05).translation(Vector::new(0.0, 0.0, -0.05)),
    );
    let _ = floor;
    let (cube, cube_collider) = world.insert(
        RigidBodyBuilder::dynamic().translation(Vector::new(0.2, 0.0, 0.03)),
        ColliderBuilder::cuboid(0.03, 0.03, 0.03).density(1000.0),
    );
    let mut dem = DemPipeline::with_settings(
        MaterialSet::paper(),
        DemSettings {
            candidates: source,
            ..Default::default()
        },
    )
    .unwrap();
    let (brass, abs) = (
        dem.materials().id("brass").unwrap(),
        dem.materials().id("abs").unwrap(),
    );
    dem.register_wall(floor_collider, &world.bodies, &mut world.colliders, abs)
        .unwrap();
    let rod = dem
        .insert_rod(
            RodBuilder::new(R, L, brass)
                .axis(Vector::X)
                .translation(Vector::new(0.0, 0.0, R)),
            &mut world.bodies,
            &mut world.colliders,
        )
        .unwrap();
    // a second rod leaning on a stock cube: that pair stays rapier's
    let leaning = dem
        .insert_rod(
            RodBuilder::new(R, L, brass)
                .axis(Vector::X)
                .translation(Vector::new(0.2, 0.0, 0.06 + R)),
            &mut world.bodies,
            &mut world.colliders,
        )
        .unwrap();
    dem.configure(&mut world.integration_parameters, 2e-7)
        .unwrap();
    for _ in 0..20_000 {
        dem.apply_forces(
            &world.integration_parameters,
            &mut world.bodies,
            &mut world.colliders,
            &world.narrow_phase,
        );
        world.step_with_events(&dem.hooks(), &());
    }
    let np = &world.narrow_phase;
    let manifolds = |a, b| {
        np.contact_pair(a, b)
            .map(|p| p.manifolds().iter().map(|m| m.points.len()).sum::<usize>())
    };
    // the DEM owns the rod-floor pair: rapier has no pair (list) or a pair without points
    let expected = match source {
        CandidateSource::NeighborList => None,
        CandidateSource::NarrowPhase => Some(0),
    };
    assert_eq!(manifolds(rod.collider, floor_collider), expected);
    assert!(dem
        .contacts()
        .iter()
        .any(|c| c.collider1 == rod.collider && c.collider2 == floor_collider));
    // cube-floor and rod-cube keep rapier's contacts
    assert!(manifolds(cube_collider, floor_collider).unwrap() > 0);
    assert!(manifolds(leaning.collider, cube_collider).unwrap() > 0);
    // the cube rests on the floor, the rod on the cube, the DEM rod on the floor (4 ms)
    assert!((world.bodies[cube].translation().z - 0.03).abs() < 1e-3);
    assert!((world.bodies[leaning.body].translation().z - (0.06 + R)).abs() < 1e-3);
    let z = world.bodies[rod.body].translation().z;
    assert!((R - z) > 0.0 && (R - z) < 1e-8, "rod overlap {}", R - z);
}

#[test]
fn far_apart_rods_make_no_pair() {
    // 40 rods on a line, 20 cm apart: neither rapier nor the DEM's list holds a pair
    let (mut w, _, brass, _) = world(0.0, 0.5);
    for i in 0..40 {
        w.insert_rod(RodBuilder::new(R, 0.01, brass).translation(Vector::new(
            0.2 * i as f64,
            0.0,
            0.0,
        )))
        .unwrap();
    }
    w.use_auto_time_step().unwrap();
    w.step();
    assert_eq!(w.physics.narrow_phase.contact_pairs().count(), 0);
    assert_eq!(w.dem.neighbor_pairs(), 0);
}
