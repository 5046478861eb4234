//! Rapier's queries see rods under the neighbour list: a rod sliding along a floor far from
//! any app collider (its collider a proxy that the DEM moves) is hit by a ray cast straight
//! down onto its axis, at its top within half the skin, all along its path; a ray past its
//! end or beside it misses it.

use rapier_rods::prelude::*;

const R: f64 = 2e-3;
const L: f64 = 20e-3;

#[test]
fn a_ray_cast_hits_a_sliding_rod_where_it_is() {
    let mut materials = MaterialSet::new();
    let soft = materials
        .insert("soft", Material::new(1e7, 0.3, 1000.0).unwrap())
        .unwrap();
    // frictionless, so that it slides the whole way
    materials
        .set_default_pair(PairProperties::new(0.0, 0.5))
        .unwrap();
    let mut w = RodWorld::new(materials);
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
        w.advance(0.005);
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
