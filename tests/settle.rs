//! A rod lying on a horizontal wall settles at the overlap its weight and the line stiffness
//! give (eqs 3-5): δ = m g / k, with k the fitted slope of eq 4.

mod common;
use common::*;
use rapier_rods::contact::stiffness::{
    effective_modulus, line_stiffness_fit, DEFAULT_MAX_LINE_LOAD,
};
use rapier_rods::prelude::*;

#[test]
fn rod_on_floor_settles_at_weight_over_line_stiffness() {
    for (name, mat) in [("brass", Material::BRASS), ("acrylic", Material::ACRYLIC)] {
        let (mut w, _, _, abs) = world(0.3, 0.3);
        let id = w.dem.materials().id(name).unwrap();
        w.set_gravity(Vector::new(0.0, 0.0, -9.81)).unwrap();
        w.insert_wall(WallBuilder::plane(Vector::ZERO, Vector::Z, abs))
            .unwrap();
        let rod = w
            .insert_rod(
                RodBuilder::new(R, L, id)
                    .axis(Vector::X)
                    .translation(Vector::new(0.0, 0.0, R)),
            )
            .unwrap();
        w.use_auto_time_step().unwrap();
        // independent expectation: the brute-force slope of eq 4
        let es = effective_modulus(mat.young_modulus, mat.poisson_ratio, 2.65e9, 0.35);
        let (k, _) = line_stiffness_fit(L, R, es, DEFAULT_MAX_LINE_LOAD);
        let m = RodShape {
            radius: R,
            length: L,
        }
        .mass(mat.density);
        let expected = m * 9.81 / k;
        // several periods of the contact oscillation, damped out at e = 0.3
        w.advance(2e-3);
        let z = w.rod_body(rod).translation().z;
        let overlap = R - z;
        assert!(
            rel(overlap, expected) < 0.01,
            "{name}: overlap {overlap:e} vs {expected:e}"
        );
        let c = &w.contacts()[0];
        assert_eq!(c.pattern(), ContactPattern::CylinderWall);
        assert!(rel(c.forces.contact_length, L) < 1e-9);
    }
}
