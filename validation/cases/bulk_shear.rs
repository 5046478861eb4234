//! Bulk case 3 (issue 10): alignment of rods in the sheared surface layer of a rotating drum,
//! against Börzsönyi et al. (2012, PRL 108, 228302): the director makes a small angle θ with the
//! streamlines, independent of the shear rate, falling as L/D grows. Reads the committed results
//! of the long run (`validation/bulk_shear/results.csv`, made by
//! `target/release/examples/bulk shear`, see `docs/bulk.md`).

use super::{
    block_standard_error, crate_root, mean_sd, num, series, CaseReport, Check, Ctx, Row, Table,
    BLOCKS,
};

/// "Small": the largest θ Börzsönyi et al. report over their particles (L/d from about 2 to 12;
/// about 20° for the shortest, under 10° for the longest), as the bound for L/D >= 2.
pub const SMALL_ANGLE_DEG: f64 = 25.0;
/// Shear-rate independence: θ at two drum rates within this (degrees).
pub const RATE_TOLERANCE_DEG: f64 = 5.0;

/// Whether row `i` is a run of the shipped seed and modulus.
fn shipped(t: &Table, i: usize) -> bool {
    t.num(i, "seed") == 1.0 && t.num(i, "young_modulus_factor") == 1.0
}

/// At L/D = 5 and Ω = 3 rad/s: θ and S2 of a second seed (the run-to-run spread: the standard
/// deviation of the two seeds) and of E doubled and halved against that spread (issue 10).
fn sensitivity(t: &Table, rep: &mut CaseReport) {
    let find = |seed: f64, factor: f64| {
        (0..t.rows.len()).find(|&i| {
            t.num(i, "aspect") == 5.0
                && t.num(i, "omega_rad_s") == 3.0
                && t.num(i, "seed") == seed
                && t.num(i, "young_modulus_factor") == factor
        })
    };
    let (Some(first), Some(second)) = (find(1.0, 1.0), find(2.0, 1.0)) else {
        return;
    };
    if let Some(se) = frame_block_error("ld5_omega3", t.num(first, "window_start_s")) {
        rep.push(
            Row::report(
                format!("L/D = 5: θ's standard error from {BLOCKS} blocks of its frames (°, seed 1)"),
                se,
            )
            .src(format!("the frames' θ (not the window's director) in {BLOCKS} blocks of the window: a second estimate of the run-to-run spread")),
        );
    }
    for (name, unit, column) in [("θ", " (°)", "theta_deg"), ("S2", "", "s2")] {
        let (v1, v2) = (t.num(first, column), t.num(second, column));
        let spread = mean_sd(&[v1, v2]).1;
        rep.push(Row::report(
            format!("L/D = 5: {name}{unit} of seed 2 (seed 1: {})", num(v1)),
            v2,
        ));
        for factor in [0.5, 2.0] {
            if let Some(i) = find(1.0, factor) {
                let row = Row::new(
                    format!("L/D = 5: |{name}(E × {factor}) - {name}(E)|{unit} within the two seeds' sd"),
                    (t.num(i, column) - v1).abs(),
                    spread,
                    Check::AtMost,
                )
                .src("issue 10: the reduced modulus must not move the result beyond its run-to-run spread");
                // θ is the case's result; S2 is shown beside it
                rep.push(if column == "s2" { row.info() } else { row });
            }
        }
    }
}

/// The standard error of the mean frame θ of run `id` from `start` (s) on: its frames in
/// [`BLOCKS`] equal blocks, the sd of the block means over √[`BLOCKS`].
fn frame_block_error(id: &str, start: f64) -> Option<f64> {
    let file = crate_root().join(format!("validation/bulk_shear/series_{id}.csv"));
    let s = Table::read(&file).ok()?;
    let theta: Vec<f64> = (0..s.rows.len())
        .filter(|&i| s.num(i, "time_s") >= start - 1e-9)
        .map(|i| s.num(i, "theta_deg"))
        .filter(|t| t.is_finite())
        .collect();
    let per_block = theta.len() / BLOCKS;
    if per_block < 2 {
        return None;
    }
    let means: Vec<f64> = theta
        .chunks_exact(per_block)
        .take(BLOCKS)
        .map(|c| mean_sd(c).0)
        .collect();
    Some(block_standard_error(&means))
}

/// The gating rows the case judges when every group of runs is there.
const GATING_ROWS: usize = 9;

/// Runs the case.
pub fn run(ctx: &Ctx) -> CaseReport {
    let mut rep = CaseReport::new(
        "bulk_shear",
        "Alignment of rods in the flowing layer of a rotating drum: S2 and θ against Börzsönyi et al. 2012 (committed long run)",
    );
    let t = match Table::read(&crate_root().join("validation/bulk_shear/results.csv")) {
        Ok(t) => t,
        Err(e) => {
            rep.errors.push(e);
            return rep;
        }
    };
    let mut table = String::from(
        "| L/D | Ω (rad/s) | rods | window (s) | layer rod-frames | layer speed (m/s) | S2 | θ (°) | mean rod angle (°) | bulk S2 (azimuthal frame) | wall (s) |\n|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    let mut by_aspect: Vec<(f64, f64, f64)> = Vec::new();
    for i in 0..t.rows.len() {
        if !shipped(&t, i) {
            continue;
        }
        let (a, w, theta, s2) = (
            t.num(i, "aspect"),
            t.num(i, "omega_rad_s"),
            t.num(i, "theta_deg"),
            t.num(i, "s2"),
        );
        table.push_str(&format!(
            "| {a} | {w} | {} | {}-{} | {} | {} | {} | {} | {} | {} | {} |\n",
            num(t.num(i, "rods")),
            num(t.num(i, "window_start_s")),
            num(t.num(i, "window_end_s")),
            num(t.num(i, "layer_rod_frames")),
            num(t.num(i, "layer_speed_m_s")),
            num(s2),
            num(theta),
            num(t.num(i, "mean_rod_angle_deg")),
            num(t.num(i, "bulk_s2_azimuthal")),
            num(t.num(i, "wall_s")),
        ));
        rep.push(
            Row::new(
                format!("L/D = {a}, Ω = {w} rad/s: alignment angle θ (°)"),
                theta,
                SMALL_ANGLE_DEG,
                Check::AtMost,
            )
            .src("Börzsönyi et al. 2012: small (≲ 20° at L/d ≈ 2, less for longer rods)"),
        );
        rep.push(Row::report(format!("L/D = {a}, Ω = {w} rad/s: S2 of the flowing layer"), s2).src(
            "Börzsönyi et al. 2012: S2 grows with L/d (about 0.4-0.5 at L/d ≈ 2 to 0.8 and more at L/d ≥ 5, read off their Fig. 3)",
        ));
        if w == 3.0 {
            by_aspect.push((a, theta, s2));
        }
    }
    sensitivity(&t, &mut rep);
    // the same L/D at two rates
    for i in (0..t.rows.len()).filter(|&i| shipped(&t, i)) {
        for j in (0..t.rows.len()).filter(|&j| shipped(&t, j)) {
            let same = t.num(i, "aspect") == t.num(j, "aspect");
            if same && t.num(i, "omega_rad_s") > t.num(j, "omega_rad_s") {
                rep.push(
                    Row::new(
                        format!(
                            "L/D = {}: θ at Ω = {} minus θ at Ω = {} rad/s (°)",
                            t.num(i, "aspect"),
                            t.num(i, "omega_rad_s"),
                            t.num(j, "omega_rad_s")
                        ),
                        t.num(i, "theta_deg") - t.num(j, "theta_deg"),
                        0.0,
                        Check::Abs(RATE_TOLERANCE_DEG),
                    )
                    .src(
                        "Börzsönyi et al. 2012: θ independent of the shear rate over three decades",
                    ),
                );
            }
        }
    }
    by_aspect.sort_by(|a, b| a.0.total_cmp(&b.0));
    for w in by_aspect.windows(2) {
        rep.push(
            Row::new(
                format!("θ at L/D = {} below θ at L/D = {} (°)", w[1].0, w[0].0),
                w[1].1,
                w[0].1,
                Check::Below,
            )
            .src("Börzsönyi et al. 2012: θ falls as L/d grows"),
        );
        rep.push(
            Row::new(
                format!("S2 at L/D = {} above S2 at L/D = {}", w[1].0, w[0].0),
                w[1].2,
                w[0].2,
                Check::AtLeast,
            )
            .src("Börzsönyi et al. 2012: S2 grows with L/d (shown, not gating: see the README)")
            .info(),
        );
    }
    rep.notes.push(format!(
        "Flowing layer: rods moving faster than 0.05 m/s relative to the drum's rigid rotation, at least one rod \
         length from the end plates, over the window; θ is the angle between the director (projected on the shear \
         plane) and their mean velocity.\n\n{table}"
    ));
    // the time series of the first run: the layer's order as the flow sets in and goes on
    if !t.rows.is_empty() {
        let (a, w) = (t.num(0, "aspect"), t.num(0, "omega_rad_s"));
        let file = format!("validation/bulk_shear/series_ld{a}_omega{w}.csv");
        match Table::read(&crate_root().join(&file)) {
            Ok(s) => {
                let col = |name: &str, scale: f64| -> Vec<(f64, f64)> {
                    (0..s.rows.len())
                        .map(|i| (s.num(i, "time_s"), scale * s.num(i, name)))
                        .filter(|p| p.1.is_finite() && p.0 > 0.0)
                        .collect()
                };
                rep.plot(
                    ctx,
                    "bulk_shear_series.png",
                    &format!(
                        "The flowing layer of the L/D = {a} drum at {w} rad/s, frame by frame: θ and 100 × S2 (the window starts at {} s)",
                        num(t.num(0, "window_start_s"))
                    ),
                    ("Rods in a rotating drum: flowing layer", "time (s)", "θ (°), 100 S2"),
                    &[
                        series("θ (degrees)", 0, false, col("theta_deg", 1.0)),
                        series("100 × S2", 1, false, col("s2", 100.0)),
                        series("mean rod angle to the flow (degrees)", 2, true, col("mean_rod_angle_deg", 1.0)),
                    ],
                );
            }
            Err(e) => rep.errors.push(e),
        }
    }
    if by_aspect.len() > 1 {
        rep.plot(
            ctx,
            "bulk_shear_alignment.png",
            "Alignment angle θ (degrees) and 100 × S2 of the flowing layer against L/D, at 3 rad/s",
            ("Rods in a rotating drum", "L/D", "θ (°), 100 S2"),
            &[
                series(
                    "θ (degrees)",
                    0,
                    false,
                    by_aspect.iter().map(|p| (p.0, p.1)).collect(),
                ),
                series(
                    "100 × S2",
                    1,
                    false,
                    by_aspect.iter().map(|p| (p.0, 100.0 * p.2)).collect(),
                ),
            ],
        );
    }
    // the alignment rows and the two moduli
    rep.require_gating_rows(GATING_ROWS, "validation/bulk_shear/results.csv");
    rep
}
