//! Case 9: time-step convergence of the paper's chute (scenes/chute_acrylic_a.json): each
//! free rod's x over time at the automatic step Δt, Δt/2 and Δt/4.

use super::{crate_root, num, series, CaseReport, Check, Ctx, Row};
use rapier_rods::app::scene::Scene;

/// x of every free rod at every sample, for the step `auto * factor`; and the step.
fn run_scene(
    scene: &Scene,
    factor: f64,
    duration: f64,
    samples: usize,
) -> Result<(Vec<Vec<f64>>, f64), String> {
    let mut built = scene.build().map_err(|e| e.to_string())?;
    let dt = built.time_step * factor;
    built.world.set_time_step(dt).map_err(|e| e.to_string())?;
    let free: Vec<_> = built
        .rods
        .iter()
        .zip(&built.fixed)
        .filter(|(_, f)| !**f)
        .map(|(h, _)| *h)
        .collect();
    let steps_total = (duration / dt).round() as usize;
    let every = steps_total / samples;
    let mut out = Vec::with_capacity(samples + 1);
    let xs = |w: &rapier_rods::RodWorld| {
        free.iter()
            .map(|h| w.rod_body(*h).translation().x)
            .collect::<Vec<_>>()
    };
    out.push(xs(&built.world));
    for i in 1..=samples * every {
        built.world.step();
        if i % every == 0 {
            out.push(xs(&built.world));
        }
    }
    Ok((out, dt))
}

/// The least observed order of convergence that passes (first order less a margin).
const MIN_ORDER: f64 = 0.8;

/// Runs the case.
pub fn run(ctx: &Ctx) -> CaseReport {
    let mut rep = CaseReport::new(
        "convergence",
        "Chute scene (acrylic, arrangement A): x of each free rod at Δt, Δt/2, Δt/4",
    );
    let duration = if ctx.fast { 0.1 } else { 0.3 };
    let samples = if ctx.fast { 100 } else { 300 };
    let path = crate_root().join("scenes/chute_acrylic_a.json");
    let scene = match Scene::load(&path) {
        Ok(s) => s,
        Err(e) => {
            rep.errors.push(format!("{}: {e}", path.display()));
            return rep;
        }
    };
    let mut runs = Vec::new();
    for f in [1.0, 0.5, 0.25] {
        match run_scene(&scene, f, duration, samples) {
            Ok(r) => runs.push(r),
            Err(e) => {
                rep.errors.push(e);
                return rep;
            }
        }
    }
    let diff = |a: &Vec<Vec<f64>>, b: &Vec<Vec<f64>>| -> Vec<f64> {
        a.iter()
            .zip(b)
            .map(|(ra, rb)| {
                ra.iter()
                    .zip(rb)
                    .map(|(x, y)| (x - y).abs())
                    .fold(0.0, f64::max)
            })
            .collect()
    };
    let d1 = diff(&runs[0].0, &runs[1].0);
    let d2 = diff(&runs[1].0, &runs[2].0);
    let (m1, m2) = (
        d1.iter().cloned().fold(0.0, f64::max),
        d2.iter().cloned().fold(0.0, f64::max),
    );
    let dt = runs[0].1;
    rep.push(Row::report(
        format!(
            "max over free rods and time of |x(Δt) - x(Δt/2)| (m), Δt = {} s",
            num(dt)
        ),
        m1,
    ));
    rep.push(Row::report(
        "max over free rods and time of |x(Δt/2) - x(Δt/4)| (m)",
        m2,
    ));
    // Rapier's symplectic Euler is first order: halving the step halves the difference
    // (order 1). Two step pairs give the order only roughly, the more so with contacts that
    // begin and end inside a step, so the bound is 0.8, not 1; any convergence at all (the
    // second difference merely smaller) would be order > 0.
    rep.push(
        Row::new(
            "observed order log2(first / second difference)",
            (m1 / m2).log2(),
            MIN_ORDER,
            Check::AtLeast,
        )
        .src("symplectic Euler is of order 1 (Hairer, Lubich & Wanner, Geometric Numerical Integration, 2006); 0.2 below it for two step pairs"),
    );
    let x_end = runs[2].0.last().cloned().unwrap_or_default();
    rep.notes.push(format!(
        "Scene `scenes/chute_acrylic_a.json` (four free acrylic rods, two fixed, 30° ABS chute), \
         {} s simulated at Δt = {} s (automatic), Δt/2 and Δt/4; x sampled every {} s. \
         Free rods' x at the end (Δt/4): {} m.",
        num(duration),
        num(dt),
        num(duration / samples as f64),
        x_end.iter().map(|x| num(*x)).collect::<Vec<_>>().join(", ")
    ));
    let t = |i: usize| i as f64 * duration / samples as f64;
    rep.plot(
        ctx,
        "convergence.png",
        "Largest difference over the free rods of x between runs at Δt and Δt/2, and at Δt/2 and Δt/4, against time.",
        ("Chute, acrylic, arrangement A: time-step convergence", "time t (s)", "max |Δx| over free rods (µm)"),
        &[
            series("|x(Δt) - x(Δt/2)|", 0, false, d1.iter().enumerate().map(|(i, d)| (t(i), d * 1e6)).collect()),
            series("|x(Δt/2) - x(Δt/4)|", 1, false, d2.iter().enumerate().map(|(i, d)| (t(i), d * 1e6)).collect()),
        ],
    );
    rep
}
