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
    let mut w = RodWorld::with_settings(materials, settings).unwrap();
    w.set_gravity(Vector::ZERO).unwrap();
    (w, acrylic, brass, abs)
}

/// Inserts the tests' soft material, "soft" (E = 10 MPa, ν = 0.3, 1000 kg/m³): its step is
/// long, so that a pour or a gas takes few steps.
pub fn insert_soft(materials: &mut MaterialSet) -> MaterialId {
    materials
        .insert("soft", Material::new(1e7, 0.3, 1000.0).unwrap())
        .unwrap()
}

/// An open box of side `side` (m) around the z axis: a floor at z = 0 and four side walls, all
/// of `material`.
pub fn open_box(w: &mut RodWorld, side: f64, material: MaterialId) {
    for (p, n) in [
        (Vector::ZERO, Vector::Z),
        (Vector::new(-0.5 * side, 0.0, 0.0), Vector::X),
        (Vector::new(0.5 * side, 0.0, 0.0), -Vector::X),
        (Vector::new(0.0, -0.5 * side, 0.0), Vector::Y),
        (Vector::new(0.0, 0.5 * side, 0.0), -Vector::Y),
    ] {
        w.insert_wall(WallBuilder::plane(p, n, material)).unwrap();
    }
}

pub fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

use rapier_rods::contact::geometry::{rod_rod_contact, RodAxis};
use rapier_rods::contact::stiffness::{effective_modulus, line_fit_half_width};
use rapier_rods::contact::{
    contact_forces, ContactPattern, ContactState, Junctions, Kinematics, LawSettings, LineLaw,
    PairConstants,
};

/// The constants of two bodies of one material at rest: no damping, no friction.
pub fn elastic_pair(e: f64, nu: f64) -> PairConstants {
    let mut materials = MaterialSet::new();
    let id = materials
        .insert("m", Material::new(e, nu, 1000.0).unwrap())
        .unwrap();
    materials
        .set_default_pair(PairProperties::new(0.0, 1.0))
        .unwrap();
    let c = materials.constants_table(rapier_rods::contact::ContactEnd::NonTensile)
        [id.0 * materials.len() + id.0];
    assert_eq!(c.e_star, effective_modulus(e, nu, e, nu));
    c
}

/// A rod axis of the paper's size.
pub fn paper_rod(center: Vector, axis: Vector) -> RodAxis {
    RodAxis {
        center,
        axis: axis.normalize(),
        half_length: 0.5 * L,
        radius: R,
    }
}

/// The normal force (N) and pattern of rod `a` on rod `b`, both at rest, under `junctions`,
/// with the default fitted line law; `None` if they do not touch.
pub fn static_rod_force(
    a: &RodAxis,
    b: &RodAxis,
    pair: &PairConstants,
    junctions: Junctions,
) -> Option<(ContactPattern, f64)> {
    let law = LineLaw::default();
    let reduced = a.radius * b.radius / (a.radius + b.radius);
    let contact = rod_rod_contact(
        a,
        b,
        junctions,
        line_fit_half_width(reduced, pair.e_star, law),
    )?;
    let body = |c: Vector| Kinematics {
        inv_mass: 1.0 / 0.0126,
        inv_inertia: Matrix::from_diagonal(Vector::splat(1e4)),
        ..Kinematics::immovable(c)
    };
    let settings = LawSettings {
        line_law: law,
        junctions,
        dt: 1e-7,
    };
    let f = contact_forces(
        &contact,
        &body(a.center),
        &body(b.center),
        pair,
        &settings,
        None,
        &mut ContactState::default(),
    )?;
    Some((f.pattern, f.normal_force))
}

/// Eq 4 / eq 13 slope by hand (the paper's eq 5 k, Figs 4-5): least squares through the
/// origin over P in (0, 10 N/m × L], for contact length `length`, effective radius `r_eff`
/// and `inv_e_sum` = Σ (1-ν²)/E (eq 4; eq 13 has 2(1-ν²)/E).
pub fn line_k(length: f64, r_eff: f64, inv_e_sum: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let (mut spd, mut sdd) = (0.0, 0.0);
    for i in 1..=200 {
        let p = 10.0 * length * i as f64 / 200.0;
        let w = (4.0 * r_eff * p * inv_e_sum / (pi * length)).sqrt();
        let d = p / (pi * length) * inv_e_sum * (1.8864 + (length / (2.0 * w)).ln());
        spd += p * d;
        sdd += d * d;
    }
    spd / sdd
}

/// Σ (1 - ν²)/E (1/Pa) of a rod of Young's modulus `rod_modulus` (Pa) on ABS, Table 1's
/// values typed here: ABS 2.65 GPa, every ν 0.35 (eq 4's compliance sum; E* is its inverse).
pub fn compliance_on_abs(rod_modulus: f64) -> f64 {
    let one_minus_nu_sq = 1.0 - 0.35f64 * 0.35;
    one_minus_nu_sq / rod_modulus + one_minus_nu_sq / 2.65e9
}

/// The mass (kg) of the paper's rod at density `density` (kg/m³), typed here: a cylinder of
/// length L and two hemispheres of radius r, `ρ (π r² L + 4/3 π r³)`.
pub fn paper_rod_mass(density: f64) -> f64 {
    let pi = std::f64::consts::PI;
    density * (pi * R * R * L + 4.0 / 3.0 * pi * R * R * R)
}

/// The paper's brass rod's mass (kg), at brass's 8530 kg/m³ (the crate's documented density).
pub fn brass_rod_mass() -> f64 {
    paper_rod_mass(8530.0)
}

/// The fitted line stiffness (eq 5, N/m) of the paper's brass rod lying on ABS: eq 4's slope
/// by hand ([`line_k`]) with Table 1's moduli typed here (brass 103 GPa, ABS 2.65 GPa,
/// ν = 0.35) over the 10 N/m fit range.
pub fn brass_on_abs_line_stiffness() -> f64 {
    line_k(L, R, compliance_on_abs(103e9))
}
