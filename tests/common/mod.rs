#![allow(dead_code)]
//! Shared scene set-up for the integration tests.

use rapier_rods::prelude::*;

pub const R: f64 = 1.98e-3;
pub const L: f64 = 117.04e-3;

/// A world with the paper's materials, no gravity, and the given pair properties for all pairs.
pub fn world(friction: f64, restitution: f64) -> (RodWorld, MaterialId, MaterialId, MaterialId) {
    world_with(friction, restitution, DemSettings::default())
}

pub fn world_with(
    friction: f64,
    restitution: f64,
    settings: DemSettings,
) -> (RodWorld, MaterialId, MaterialId, MaterialId) {
    let mut materials = MaterialSet::paper();
    materials
        .set_default_pair(PairProperties::new(friction, restitution))
        .unwrap();
    let (acrylic, brass, abs) = (
        materials.id("acrylic").unwrap(),
        materials.id("brass").unwrap(),
        materials.id("abs").unwrap(),
    );
    let mut w = RodWorld::with_settings(materials, settings);
    w.set_gravity(Vector::ZERO);
    (w, acrylic, brass, abs)
}

pub fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}
