//! Case 7: a free symmetric brass rod spun about a tilted axis: the body-frame precession
//! rate against Euler's equations (eq 2), `Ω = (I_z - I_x)/I_x ω_z`, and the drift of energy
//! and angular momentum of rapier's explicit gyroscopic update.

use super::theory::{self, BRASS};
use super::{num, CaseReport, Check, Ctx, Row};
use rapier_rods::prelude::*;
use std::f64::consts::PI;

/// (precession rate measured, analytic, energy drift, angular-momentum drift).
pub fn spin(omega_z: f64, dt: f64, steps: usize) -> (f64, f64, f64, f64) {
    let mut materials = MaterialSet::paper();
    materials
        .set_default_pair(PairProperties::new(0.0, 1.0))
        .unwrap();
    let brass = materials.id("brass").unwrap();
    let mut w = RodWorld::new(materials);
    w.set_gravity(Vector::ZERO).unwrap();
    let (ix, iz) = theory::rod_inertia(theory::R, theory::L, BRASS.rho);
    let omega = Vector::new(0.02 * omega_z, 0.0, omega_z);
    let rod = w
        .insert_rod(RodBuilder::new(theory::R, theory::L, brass).angvel(omega))
        .unwrap();
    w.set_time_step(dt).unwrap();
    let body_omega = |w: &RodWorld| {
        let rb = w.rod_body(rod);
        rb.rotation().inverse() * rb.angvel()
    };
    let energy = |b: Vector| 0.5 * (ix * (b.x * b.x + b.y * b.y) + iz * b.z * b.z);
    let momentum = |w: &RodWorld| {
        let b = body_omega(w);
        *w.rod_body(rod).rotation() * Vector::new(ix * b.x, ix * b.y, iz * b.z)
    };
    let b0 = body_omega(&w);
    let (e0, l0) = (energy(b0), momentum(&w));
    let expected = (iz - ix) / ix * b0.z;
    let mut angle = 0.0f64;
    let mut last = b0.y.atan2(b0.x);
    for _ in 0..steps {
        w.step();
        let b = body_omega(&w);
        let a = b.y.atan2(b.x);
        let mut d = a - last;
        if d > PI {
            d -= 2.0 * PI;
        } else if d < -PI {
            d += 2.0 * PI;
        }
        angle += d;
        last = a;
    }
    let de = (energy(body_omega(&w)) - e0).abs() / e0;
    let dl = (momentum(&w) - l0).length() / l0.length();
    (angle / w.time(), expected, de, dl)
}

/// Runs the case.
pub fn run(ctx: &Ctx) -> CaseReport {
    let mut rep = CaseReport::new(
        "rotation",
        "Free symmetric rod: precession rate against Euler's equations; energy and angular momentum drift",
    );
    let (steps, combos): (usize, Vec<(f64, f64)>) = if ctx.fast {
        (10_000, vec![(20.0, 1e-7), (200.0, 2e-7)])
    } else {
        let mut c = Vec::new();
        for dt in [1e-7, 2e-7] {
            for wz in [20.0, 50.0, 200.0] {
                c.push((wz, dt));
            }
        }
        (100_000, c)
    };
    let mut table = format!(
        "Brass rod r = 1.98 mm, L = 117.04 mm, spun at ω = (0.02 ω_z, 0, ω_z), {steps} steps.\n\n\
         | ω_z (rad/s) | Δt (s) | rate measured (rad/s) | analytic | rate error | energy drift | momentum drift | energy drift / (N (ω_z Δt)²) |\n\
         |---:|---:|---:|---:|---:|---:|---:|---:|\n"
    );
    for (wz, dt) in combos {
        let (rate, expected, de, dl) = spin(wz, dt, steps);
        // Every row is judged. Rapier's explicit gyroscopic update has a local error of order
        // (ω Δt)², so over N steps the energy and the angular momentum may drift by up to
        // N (ω_z Δt)² (the measured constant of the energy drift is about 0.8); the body-frame
        // rate follows ω_z, whose drift is that of the energy, so its tolerance is 1e-5 plus
        // twice the measured energy drift.
        let bound = steps as f64 * (wz * dt).powi(2);
        rep.push(
            Row::new(
                format!("ω_z = {wz} rad/s, Δt = {dt:e} s: body-frame precession rate (rad/s)"),
                rate,
                expected,
                Check::Rel(1e-5 + 2.0 * de),
            )
            .src("(I_z - I_x)/I_x ω_z (Euler, eq 2); tolerance 1e-5 + 2 × energy drift"),
        );
        for (q, d) in [("energy", de), ("angular momentum", dl)] {
            rep.push(
                Row::new(
                    format!(
                        "ω_z = {wz} rad/s, Δt = {dt:e} s: relative {q} drift over {steps} steps"
                    ),
                    d,
                    bound,
                    Check::AtMost,
                )
                .src("conserved torque-free; explicit update: at most N (ω_z Δt)²"),
            );
        }
        table.push_str(&format!(
            "| {wz} | {dt:e} | {} | {} | {} | {} | {} | {} |\n",
            num(rate),
            num(expected),
            num(rate / expected - 1.0),
            num(de),
            num(dl),
            num(de / (steps as f64 * (wz * dt).powi(2)))
        ));
    }
    rep.notes.push(table);
    rep
}
