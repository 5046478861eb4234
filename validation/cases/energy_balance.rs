//! Case 12: the energy balance of the paper's chute runs (scenes/chute_{brass,acrylic}_a.json,
//! paper's laws): translational and rotational kinetic, gravitational and elastic energy
//! plus what the normal dashpots and friction took must stay constant (the first law: the
//! scene has no other source or sink). The ledger's terms are each tested against closed
//! forms in tests/energy.rs (½ m v² (1 - e²) of an impact, μ N per metre slid, ...); here
//! their sum is judged over a whole run with every pattern, at every step.

use super::{crate_root, series, CaseReport, Check, Ctx, Row};
use rapier_rods::app::output::ClosingError;
use rapier_rods::app::scene::Scene;
use rapier_rods::EnergyBalance;

/// The criterion of issue 9: the sum constant to within 1% of the largest change of a term.
const TOLERANCE: f64 = 0.01;

/// One chute run: the closing error at every step, and the balance every `every` steps.
fn run_chute(
    name: &str,
    duration: f64,
    samples: usize,
) -> Result<(ClosingError, Vec<EnergyBalance>), String> {
    let path = crate_root().join(format!("scenes/{name}.json"));
    let scene = Scene::load(&path).map_err(|e| e.to_string())?;
    let mut built = scene.build().map_err(|e| e.to_string())?;
    let world = &mut built.world;
    let steps = (duration / world.time_step()).ceil() as u64;
    let every = (steps / samples as u64).max(1);
    let first = world.energy();
    let mut closing = ClosingError::default();
    closing.add(&first, &first);
    let mut rows = vec![first];
    for step in 1..=steps {
        world.step();
        let balance = world.energy();
        closing.add(&balance, &first);
        if step % every == 0 {
            rows.push(balance);
        }
    }
    Ok((closing, rows))
}

pub fn run(ctx: &Ctx) -> CaseReport {
    let mut report = CaseReport::new(
        "energy_balance",
        "Chute runs (brass and acrylic, arrangement A, paper's laws): the energy balance closes at every step",
    );
    // the whole run; the fast subset stops after the first impacts on the gate (0.3 s)
    let duration = if ctx.fast { 0.32 } else { 0.6 };
    for name in ["chute_brass_a", "chute_acrylic_a"] {
        let (closing, rows) = match run_chute(name, duration, 400) {
            Ok(r) => r,
            Err(e) => {
                report.errors.push(format!("{name}: {e}"));
                continue;
            }
        };
        report.push(
            Row::new(
                format!("{name}: largest |Σ(t) - Σ(0)| / largest change of a term, every step over {duration} s"),
                closing.ratio(),
                TOLERANCE,
                Check::AtMost,
            )
            .src("first law (no source or sink but those the ledger counts)"),
        );
        report.push(Row::report(
            format!("{name}: largest change of a term (J)"),
            closing.largest_term,
        ));
        report.push(Row::report(
            format!("{name}: time of the largest closing error (s)"),
            closing.worst_time,
        ));
        let start = rows[0];
        let curve = |label: &str, k: usize, f: fn(&EnergyBalance) -> f64| {
            let points = rows
                .iter()
                .map(|b| (b.time, 1e3 * (f(b) - f(&start))))
                .collect();
            series(label, k, false, points)
        };
        report.plot(
            ctx,
            &format!("energy_balance_{name}.png"),
            &format!("{name}: change of each term and of their sum (mJ)"),
            (name, "t (s)", "change since t = 0 (mJ)"),
            &[
                curve("kinetic", 0, |b| b.translational + b.rotational),
                curve("gravitational", 1, |b| b.gravitational),
                curve("elastic", 2, |b| {
                    b.normal_elastic + b.tangential_elastic + b.rolling_elastic
                }),
                curve("normal damping", 3, |b| b.normal_damping),
                curve("friction", 4, |b| b.friction + b.rolling_resistance),
                curve("sum", 5, EnergyBalance::total),
            ],
        );
    }
    report
}
