//! Bulk case 2 (issue 10): discharge of a flat-bottomed silo of rods (L/D = 2) through a
//! circular orifice; the flow rates against the orifice diameter fitted to a Beverloo law with
//! its exponent free. Reads the committed results of the long run
//! (`validation/bulk_hopper/results.csv` and `fit.json`, made by
//! `target/release/examples/bulk hopper`, see `docs/bulk.md`).

use super::{
    block_standard_error, crate_root, num, series, CaseReport, Check, Ctx, Row, Table, BLOCKS,
};

/// The exponent of Beverloo's law for a circular orifice in 3-D (Beverloo et al. 1961), found
/// for rods too (Pongó et al. 2021, and the works they cite), and the tolerance.
pub const EXPONENT: (f64, f64) = (2.5, 0.3);

/// The gating rows the case judges when every group of runs is there.
const GATING_ROWS: usize = 3;

/// Runs the case.
pub fn run(ctx: &Ctx) -> CaseReport {
    let mut rep = CaseReport::new(
        "bulk_hopper",
        "Silo discharge of rods (L/D = 2): Beverloo fit W = C (D_o - k d)^b, b free; clogging (committed long run)",
    );
    let dir = crate_root().join("validation/bulk_hopper");
    let t = match Table::read(&dir.join("results.csv")) {
        Ok(t) => t,
        Err(e) => {
            rep.errors.push(e);
            return rep;
        }
    };
    let fit: serde_json::Value = match std::fs::read_to_string(dir.join("fit.json"))
        .map_err(|e| e.to_string())
        .and_then(|s| serde_json::from_str(&s).map_err(|e| e.to_string()))
    {
        Ok(v) => v,
        Err(e) => {
            rep.errors.push(format!("fit.json: {e}"));
            return rep;
        }
    };
    let f = |k: &str| fit[k].as_f64().unwrap_or(f64::NAN);
    rep.push(
        Row::new("Beverloo exponent b (k, C and b fitted)", f("b"), EXPONENT.0, Check::Abs(EXPONENT.1))
            .src("Beverloo et al. 1961 (5/2 for a circular orifice); Pongó et al. 2021 for rods; ±0.3 (issue 10)"),
    );
    rep.push(Row::report(
        "k of that fit (orifice reduction, rod diameters)",
        f("k"),
    ));
    rep.push(
        Row::new(
            "b with k = 1.5 held",
            f("b_with_k_1_5"),
            EXPONENT.0,
            Check::Abs(EXPONENT.1),
        )
        .src("the same, with the usual k of spheres")
        .info(),
    );
    rep.push(
        Row::report(
            "Beverloo C with b = 2.5, k = 1.5 (W / (ρ_b √g (D_o - 1.5 d)^2.5))",
            f("beverloo_c_with_b_2_5_k_1_5"),
        )
        .src("0.55-0.65 for spheres (Nedderman 1992)"),
    );
    let mut table = String::from(
        "| D_o (mm) | E / E₀ | D_o / d | D_o / rod length | W (kg/s) | ± se | rods out | window (s) | clogged | bed φ | wall (s) |\n|---:|---:|---:|---:|---:|---:|---:|---:|:---:|---:|---:|\n",
    );
    let mut points = Vec::new();
    for i in 0..t.rows.len() {
        let d = t.num(i, "orifice_m");
        let w = t.num(i, "mass_rate_kg_s");
        table.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {}-{} | {} | {} | {} |\n",
            num(d * 1e3),
            num(t.num(i, "young_modulus_factor")),
            num(t.num(i, "orifice_over_d")),
            num(t.num(i, "orifice_over_rod_length")),
            num(w),
            num(t.num(i, "mass_rate_se_kg_s")),
            num(t.num(i, "removed")),
            num(t.num(i, "window_start_s")),
            num(t.num(i, "window_end_s")),
            t.text(i, "clogged"),
            num(t.num(i, "bed_volume_fraction")),
            num(t.num(i, "wall_s")),
        ));
        if fitted(&t, i) && t.text(i, "clogged") != "true" {
            points.push((d * 1e3, w));
        }
    }
    sensitivity(&t, &dir, &mut rep);
    let clogged: Vec<String> = (0..t.rows.len())
        .filter(|&i| fitted(&t, i) && t.text(i, "clogged") == "true")
        .map(|i| format!("{} mm", num(t.num(i, "orifice_m") * 1e3)))
        .collect();
    rep.notes.push(format!(
        "{}\n\n{table}\nClogged (no rod out over the run's last 0.05 s): {}.\n\nFit: `{}`",
        t.remarks.join(" "),
        if clogged.is_empty() {
            "none".to_string()
        } else {
            clogged.join(", ")
        },
        fit
    ));
    // the same fit on the rates of the runs' second half (0.2 s to the end), from the sink
    // series: how much the window, and so the flows' transients, move the exponent
    let late: Vec<(f64, f64)> = (0..t.rows.len())
        .filter(|&i| fitted(&t, i) && t.text(i, "clogged") != "true")
        .filter_map(|i| {
            let d = t.num(i, "orifice_m");
            let s = Table::read(&dir.join(format!("sink_{:.1}mm.csv", d * 1e3))).ok()?;
            let pts: Vec<(f64, f64)> = (0..s.rows.len())
                .map(|k| (s.num(k, "time_s"), s.num(k, "mass_kg")))
                .filter(|p| p.0 >= 0.2)
                .collect();
            (pts.len() > 2).then(|| (d, line(&pts).0))
        })
        .collect();
    if late.len() >= 3 {
        let (k_late, b_late) = free_fit(&late, 2e-3);
        rep.push(
            Row::new(
                "b of the free fit on the rates after 0.2 s",
                b_late,
                EXPONENT.0,
                Check::Abs(EXPONENT.1),
            )
            .src("the same law; a later window of the same runs")
            .info(),
        );
        rep.push(Row::report("k of that fit (rod diameters)", k_late));
        rep.notes.push(format!(
            "Rates after 0.2 s (kg/s): {}.",
            late.iter()
                .map(|p| format!("{} mm: {}", num(p.0 * 1e3), num(p.1)))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    let (k, b, c) = (f("k"), f("b"), f("C"));
    let d_rod = 2e-3;
    // the fitted law from k d (where it vanishes) to the largest orifice
    let largest = points.iter().map(|p| p.0).fold(0.0, f64::max);
    let smallest = (k * d_rod * 1e3).max(0.0);
    let curve: Vec<(f64, f64)> = (0..=60)
        .map(|i| smallest + (largest - smallest) * i as f64 / 60.0)
        .map(|dmm| (dmm, c * (dmm * 1e-3 - k * d_rod).max(0.0).powf(b)))
        .filter(|p| p.1.is_finite())
        .collect();
    // the discharged mass against time, one line an orifice
    let mut lines = Vec::new();
    for i in (0..t.rows.len()).filter(|&i| fitted(&t, i)) {
        let d = t.num(i, "orifice_m") * 1e3;
        let file = dir.join(format!("sink_{d:.1}mm.csv"));
        match Table::read(&file) {
            Ok(s) => lines.push(series(
                &format!("D_o = {} mm", num(d)),
                i,
                false,
                (0..s.rows.len())
                    .map(|k| (s.num(k, "time_s"), 1e3 * s.num(k, "mass_kg")))
                    .collect(),
            )),
            Err(e) => rep.errors.push(e),
        }
    }
    rep.plot(
        ctx,
        "bulk_hopper_mass.png",
        "Mass discharged against time after the opening, one line an orifice (the rate is fitted from 0.1 s on)",
        ("Silo discharge of rods, L/D = 2", "time (s)", "mass out (g)"),
        &lines,
    );
    rep.plot(
        ctx,
        "bulk_hopper_rate.png",
        "Mass flow rate against orifice diameter, with the fitted W = C (D_o - k d)^b",
        (
            "Silo discharge of rods, L/D = 2",
            "orifice diameter D_o (mm)",
            "mass flow rate W (kg/s)",
        ),
        &[
            series("ours", 0, false, points),
            series(
                &format!("fit: b = {}, k = {}", num(b), num(k)),
                1,
                true,
                curve,
            ),
        ],
    );
    // the Beverloo exponent and the two moduli
    rep.require_gating_rows(GATING_ROWS, "validation/bulk_hopper");
    rep
}

/// Whether row `i` is of the fitted series: the shipped modulus.
fn fitted(t: &Table, i: usize) -> bool {
    t.num(i, "young_modulus_factor") == 1.0
}

/// The spread of a run's W from its own series: the window cut into [`BLOCKS`] blocks of
/// equal time, the rate fitted in each, and the standard deviation of their mean (what an
/// independent rerun's W would scatter by, if the blocks are independent). `None` without
/// enough samples.
fn rate_spread(series: &[(f64, f64)], start: f64) -> Option<f64> {
    let window: Vec<(f64, f64)> = series.iter().copied().filter(|p| p.0 >= start).collect();
    let (t0, t1) = (window.first()?.0, window.last()?.0);
    let width = (t1 - t0) / BLOCKS as f64;
    let rates: Vec<f64> = (0..BLOCKS)
        .map(|b| {
            let (lo, hi) = (t0 + b as f64 * width, t0 + (b + 1) as f64 * width);
            let block: Vec<(f64, f64)> = window
                .iter()
                .copied()
                .filter(|p| p.0 >= lo - 1e-12 && p.0 <= hi + 1e-12)
                .collect();
            (block.len() > 2).then(|| line(&block).0)
        })
        .collect::<Option<_>>()?;
    Some(block_standard_error(&rates))
}

/// At the orifice of the runs off the shipped modulus: E doubled and halved against the
/// run-to-run spread of W at the shipped E (issue 10), that spread estimated from the run
/// itself ([`rate_spread`]).
fn sensitivity(t: &Table, dir: &std::path::Path, rep: &mut CaseReport) {
    let Some(check_orifice) = (0..t.rows.len())
        .find(|&i| !fitted(t, i))
        .map(|i| t.num(i, "orifice_m"))
    else {
        return;
    };
    let rate = |factor: f64| {
        (0..t.rows.len())
            .find(|&i| {
                t.num(i, "young_modulus_factor") == factor && t.num(i, "orifice_m") == check_orifice
            })
            .map(|i| (t.num(i, "mass_rate_kg_s"), t.num(i, "window_start_s")))
    };
    let Some((w, start)) = rate(1.0) else {
        return;
    };
    let file = dir.join(format!("sink_{:.1}mm.csv", check_orifice * 1e3));
    let Some(spread) = Table::read(&file).ok().and_then(|s| {
        let pts: Vec<(f64, f64)> = (0..s.rows.len())
            .map(|k| (s.num(k, "time_s"), s.num(k, "mass_kg")))
            .collect();
        rate_spread(&pts, start)
    }) else {
        rep.errors
            .push(format!("{}: no rate spread", file.display()));
        return;
    };
    let mm = num(check_orifice * 1e3);
    rep.push(Row::report(
        format!("W at {mm} mm: run-to-run spread / W ({BLOCKS} blocks of its window)"),
        spread / w,
    ));
    for factor in [0.5, 2.0] {
        if let Some((w_factor, _)) = rate(factor) {
            rep.push(
                Row::new(
                    format!("|W(E × {factor}) - W(E)| at {mm} mm (kg/s) within W's run-to-run spread"),
                    (w_factor - w).abs(),
                    spread,
                    Check::AtMost,
                )
                .src("issue 10: the reduced modulus must not move the result beyond its run-to-run spread"),
            );
        }
    }
}

/// Least-squares slope and intercept of y against x.
fn line(points: &[(f64, f64)]) -> (f64, f64) {
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxy / sxx, my - sxy / sxx * mx)
}

/// W = C (D_o - k d)^b with k on a grid of 0.01 d and C, b by least squares on the logs:
/// (k, b) of the smallest residual.
fn free_fit(points: &[(f64, f64)], d: f64) -> (f64, f64) {
    let smallest = points.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let mut best = (f64::NAN, f64::NAN, f64::INFINITY);
    let mut k = 0.0;
    while k * d < smallest - 0.05 * d {
        let logs: Vec<(f64, f64)> = points
            .iter()
            .map(|p| ((p.0 - k * d).ln(), p.1.ln()))
            .collect();
        let (b, c) = line(&logs);
        let sse: f64 = logs.iter().map(|p| (p.1 - c - b * p.0).powi(2)).sum();
        if sse < best.2 {
            best = (k, b, sse);
        }
        k += 0.01;
    }
    (best.0, best.1)
}
