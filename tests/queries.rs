//! Rapier's queries see rods under the neighbour list: a rod sliding along a floor far from
//! any app collider (its collider a proxy that the DEM moves) is hit by a ray cast straight
//! down onto its axis, at its top within half the skin, all along its path; a ray past its
//! end or beside it misses it.

mod common;
use common::insert_soft;
use rapier_rods::prelude::*;

const R: f64 = 2e-3;
const L: f64 = 20e-3;

/// A world of one soft material (E = 10 MPa, ν = 0.3, 1000 kg/m³) whose pairs have `friction`
/// and `restitution`.
fn soft_world(friction: f64, restitution: f64) -> (RodWorld, MaterialId) {
    let mut materials = MaterialSet::new();
    let soft = insert_soft(&mut materials);
    materials
        .set_default_pair(PairProperties::new(friction, restitution))
        .unwrap();
    (RodWorld::new(materials), soft)
}

#[test]
fn a_ray_cast_hits_a_sliding_rod_where_it_is() {
    // frictionless, so that it slides the whole way
    let (mut w, soft) = soft_world(0.0, 0.5);
    w.set_gravity(Vector::new(0.0, 0.0, -9.81)).unwrap();
    w.insert_wall(WallBuilder::plane(Vector::ZERO, Vector::Z, soft))
        .unwrap();
    let rod = w
        .insert_rod(
            RodBuilder::new(R, L, soft)
                .axis(Vector::X)
                .translation(Vector::new(0.0, 0.0, R))
                .linvel(Vector::new(0.5, 0.0, 0.0)),
        )
        .unwrap();
    w.use_auto_time_step().unwrap();
    let skin = w.dem.skin();
    let collider = w.dem.rods().next().unwrap().0.collider;
    let down = |x: f64, y: f64| Ray::new(Vector::new(x, y, 0.1), Vector::new(0.0, 0.0, -1.0));
    let mut checks = 0;
    while w.time() < 0.1 {
        w.advance(0.005).unwrap();
        let c = w.rod_body(rod).translation();
        // onto the axis: the rod, at its top
        let (hit, toi) = w
            .physics
            .cast_ray(&down(c.x, c.y), 1.0, true, QueryFilter::default())
            .expect("a ray onto the rod hits something");
        assert_eq!(
            hit,
            collider,
            "t = {}: the ray onto the rod missed it",
            w.time()
        );
        let top = 0.1 - toi;
        assert!(
            (top - 2.0 * R).abs() <= 0.5 * skin + 1e-9,
            "t = {}: hit at z = {top}, the rod's top at {} (skin {skin})",
            w.time(),
            2.0 * R
        );
        // past its end, and beside it: not the rod
        for (x, y) in [(c.x + 0.5 * L + R + skin, c.y), (c.x, c.y + R + skin)] {
            let hit = w
                .physics
                .cast_ray(&down(x, y), 1.0, true, QueryFilter::default());
            assert!(
                hit.is_none_or(|(h, _)| h != collider),
                "t = {}: a ray at ({x}, {y}) past the rod hit it",
                w.time()
            );
        }
        checks += 1;
    }
    // it slid far past the proxy's tolerance: the DEM kept moving the collider
    let travelled = w.rod_body(rod).translation().x;
    assert!(travelled > 100.0 * skin, "slid only {travelled} m");
    assert!(checks >= 20);
}

/// Distance (m) between the axis ends of a rod of half-length `h` at poses `a` and `b`.
fn ends_apart(a: &Pose, b: &Pose, h: f64) -> f64 {
    let ends = |p: &Pose| {
        let axis = p.rotation * Vector::Z;
        [p.translation - axis * h, p.translation + axis * h]
    };
    let (ea, eb) = (ends(a), ends(b));
    (ea[0] - eb[0]).length().max((ea[1] - eb[1]).length())
}

#[test]
fn no_proxy_of_a_gas_falls_more_than_half_the_skin_behind_its_rod() {
    // 125 rods flying and spinning in a closed box, far from any app collider: every collider
    // is a proxy. The proxies are moved in batches, but none may lag its rod by more than the
    // tolerance (half the skin) plus the step's own travel, checked after every step.
    let (mut w, soft) = soft_world(0.3, 0.9);
    for axis in [Vector::X, Vector::Y, Vector::Z] {
        for side in [-1.0, 1.0] {
            // a plane 5 cm from the centre, facing it
            w.insert_wall(WallBuilder::plane(axis * (0.05 * side), -axis * side, soft))
                .unwrap();
        }
    }
    let mut seed = 7u64;
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut rods = Vec::new();
    for i in 0..125 {
        let (x, y, z) = ((i % 5) as f64, ((i / 5) % 5) as f64, (i / 25) as f64);
        let at = Vector::new(x - 2.0, y - 2.0, z - 2.0) * 0.016;
        let axis = Vector::new(next(), next(), next()).normalize();
        let v = Vector::new(next(), next(), next()) * 2.0;
        let spin = Vector::new(next(), next(), next()) * 200.0;
        let h = w
            .insert_rod(
                RodBuilder::new(R, L, soft)
                    .translation(at)
                    .axis(axis)
                    .linvel(v)
                    .angvel(spin),
            )
            .unwrap();
        rods.push(h);
    }
    w.use_auto_time_step().unwrap();
    let (skin, dt) = (w.dem.skin(), w.time_step());
    let mut largest: f64 = 0.0;
    for _ in 0..3000 {
        w.step();
        for h in &rods {
            let body = &w.physics.bodies[h.body];
            // what a rod's end travels in one step: the lag is measured before it
            let travel = (body.linvel().length() + body.angvel().length() * 0.5 * L) * dt;
            let collider = w.physics.colliders[h.collider].position();
            let lag = ends_apart(collider, body.position(), 0.5 * L);
            assert!(
                lag <= 0.5 * skin + travel + 1e-12,
                "a proxy lags its rod by {lag} m (tolerance {} m, a step's travel {travel} m)",
                0.5 * skin
            );
            largest = largest.max(lag / (0.5 * skin));
        }
    }
    // the rods did leave their proxies behind, up to the tolerance, and stayed in the box
    assert!(largest > 0.5, "largest lag only {largest} of the tolerance");
    for h in &rods {
        let c = w.physics.bodies[h.body].translation();
        assert!(c.abs().max_element() < 0.05, "a rod left the box: {c:?}");
    }
}
