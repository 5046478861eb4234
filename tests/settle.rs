//! A rod lying on a horizontal wall settles at the overlap its weight and the contact laws
//! give: the line of eqs 3-5 (k δ, k the fitted slope of eq 4) and the two caps that touch the
//! wall at the rod's ends (eq 9, k₉ δ^1.5 each), m g = k δ + 2 k₉ δ^1.5.

mod common;
use common::*;
use rapier_rods::prelude::*;

/// The overlap δ (m) at which a flat rod of mass `m` (kg) rests on the wall: the root of
/// `k δ + 2 k₉ δ^1.5 = m g` (line stiffness `k` in N/m, cap constant `k9` in N/m^1.5), by
/// bisection (the left side rises with δ).
fn resting_overlap(m: f64, k: f64, k9: f64) -> f64 {
    let weight = m * 9.81;
    let (mut lo, mut hi) = (0.0, weight / k);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if k * mid + 2.0 * k9 * mid.powf(1.5) < weight {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn rod_on_floor_settles_where_its_line_and_caps_carry_its_weight() {
    // Table 1's moduli and the crate's documented densities, typed here
    for (name, modulus, density) in [("brass", 103e9, 8530.0), ("acrylic", 3.14e9, 1190.0)] {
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
        // independent expectation: eq 4's slope by hand, eq 9 typed, k₉ = (4/3) √r E*
        let compliance = compliance_on_abs(modulus);
        let k = line_k(L, R, compliance);
        let k9 = 4.0 / 3.0 * R.sqrt() / compliance;
        let expected = resting_overlap(paper_rod_mass(density), k, k9);
        // several periods of the contact oscillation, damped out at e = 0.3
        w.advance(2e-3).unwrap();
        let z = w.rod_body(rod).translation().z;
        let overlap = R - z;
        // settled to 1.7e-9 (brass) and 1.3e-8 (acrylic); the line alone, m g / k, is 1.4e-4
        // and 6.9e-5 away, so the bound sees the caps
        assert!(
            rel(overlap, expected) < 1e-6,
            "{name}: overlap {overlap:e} vs {expected:e}"
        );
        let c = &w.contacts()[0];
        assert_eq!(c.pattern(), ContactPattern::CylinderWall);
        assert!(rel(c.forces.contact_length, L) < 1e-9);
    }
}
