//! Case 2: discharge of a flat-bottomed silo of rods through a circular orifice (issue 10).
//!
//! The silo is filled once (rods inserted dilute over a closed floor, settled, written as a
//! packing); each orifice run starts from that packing with the floor opened (the gate drawn at
//! t = 0), removes the rods that leave through a sink below the floor and fits the discharged
//! mass against time over a window of steady flow. The flow rates are then fitted to
//! W = C (D_o - k d)^b with C, k and b free (k on a grid, C and b by least squares in logs).

use super::common::{mean_sd, run_variant, second_half, set_step_fraction, write};
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::path::Path;

/// Rod radius (m); L/D = 2.
const RADIUS: f64 = 1e-3;
const DIAMETER: f64 = 2.0 * RADIUS;
const LENGTH: f64 = 2.0 * DIAMETER;
/// Tip-to-tip length of a rod (m).
const ROD_LENGTH: f64 = LENGTH + DIAMETER;
const DENSITY: f64 = 2500.0;
const G: f64 = 9.80665;
/// Start of the flow-rate window after the opening (s): the first rods reach the sink and
/// the flow reaches its rate.
const WINDOW_START: f64 = 0.1;

/// The case's size.
#[derive(Clone, Copy, Debug)]
pub struct Size {
    /// Rods.
    pub count: usize,
    /// Silo width and depth (m).
    pub width: f64,
    /// Orifice diameters (m).
    pub orifices: &'static [f64],
    /// Insertion seed.
    pub seed: u64,
}

/// The size run by default (what fits a session on 2 shared cores), and the full size.
pub fn size(quick: bool, full: bool) -> Size {
    if quick {
        Size {
            count: 400,
            width: 0.02,
            orifices: &[0.008, 0.012],
            seed: 1,
        }
    } else if full {
        Size {
            count: 10_000,
            width: 0.06,
            orifices: &[0.018, 0.021, 0.024, 0.027, 0.030],
            seed: 1,
        }
    } else {
        Size {
            count: 5000,
            width: 0.048,
            orifices: &[0.015, 0.018, 0.021, 0.024],
            seed: 1,
        }
    }
}

fn rod_mass() -> f64 {
    DENSITY * std::f64::consts::PI * RADIUS * RADIUS * (LENGTH + 4.0 / 3.0 * RADIUS)
}

fn insert_height(s: &Size) -> f64 {
    s.count as f64 * rod_mass() / DENSITY / (0.2 * s.width * s.width)
}

/// The fill scene: the shipped one with this size.
pub fn fill_scene(base: &Value, s: &Size) -> Result<Value, String> {
    let h0 = insert_height(s);
    let half = 0.5 * s.width;
    let mut v = base.clone();
    v["walls"][0]["silo"] =
        json!({ "width": s.width, "depth": s.width, "height": h0 + 0.005, "orifice": "none" });
    let ins = &mut v["insert"][0];
    ins["region"] = json!({ "box": { "min": [-half, -half, 0], "max": [half, half, h0] } });
    ins["count"] = json!(s.count);
    ins["seed"] = json!(s.seed);
    let fall = (2.0 * h0 / G).sqrt();
    v["duration"] = json!(fall + 0.25);
    v["impact_speed"] = json!(G * fall);
    v["name"] = json!(format!(
        "silo fill: {} rods (L/D = 2) settled on a closed floor",
        s.count
    ));
    let t = fall + 0.25;
    v["output"] = json!({ "sample_interval": t, "contact_interval": t, "vtk_interval": t });
    set_step_fraction(&mut v, 0.1)?;
    Ok(v)
}

/// Beverloo's estimate of the mass rate (kg/s) for the run's length: C = 0.58, k = 1.5,
/// bulk density 0.6 ρ (for sizing only).
fn rate_estimate(orifice: f64) -> f64 {
    0.58 * 0.6 * DENSITY * G.sqrt() * (orifice - 1.5 * DIAMETER).max(DIAMETER).powf(2.5)
}

/// The discharge scene through an orifice of diameter `orifice`, from the fill's packing.
pub fn discharge_scene(
    base: &Value,
    s: &Size,
    packing: &Path,
    orifice: f64,
) -> Result<Value, String> {
    let h0 = insert_height(s);
    let mut v = base.clone();
    v["walls"][0]["silo"] = json!({
        "width": s.width, "depth": s.width, "height": h0 + 0.005,
        "orifice": { "circle": { "diameter": orifice, "segments": 32 } }
    });
    v["packing"] = json!({ "read": packing.display().to_string() });
    let quarter = 0.25 * s.width;
    v["measure"][0]["region"] =
        json!({ "box": { "min": [-quarter, -quarter, 0.005], "max": [quarter, quarter, 0.025] } });
    // the steady window: until about 40% of the rods are out, 0.25 s at least, 0.35 s at most
    let rods_per_s = rate_estimate(orifice) / rod_mass();
    let t = (WINDOW_START + 0.4 * s.count as f64 / rods_per_s).clamp(0.25, 0.35);
    v["duration"] = json!(t);
    v["output"] = json!({ "sample_interval": t, "contact_interval": t, "vtk_interval": t });
    v["name"] = json!(format!("silo discharge, orifice {:.0} mm", orifice * 1e3));
    set_step_fraction(&mut v, 0.1)?;
    Ok(v)
}

/// The sink's series: (time, mass removed).
fn sink_series(run_dir: &Path) -> Result<Vec<(f64, f64)>, String> {
    let p = run_dir.join("sink_outlet.csv");
    let text = std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?;
    Ok(text
        .lines()
        .skip(1)
        .filter_map(|l| {
            let c: Vec<f64> = l.split(',').filter_map(|x| x.parse().ok()).collect();
            (c.len() >= 3).then(|| (c[0], c[2]))
        })
        .collect())
}

/// Least-squares slope and intercept of y against x, with the slope's standard error.
pub fn fit_line(points: &[(f64, f64)]) -> (f64, f64, f64) {
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let sse: f64 = points
        .iter()
        .map(|p| (p.1 - intercept - slope * p.0).powi(2))
        .sum();
    let se = if points.len() > 2 {
        (sse / (n - 2.0) / sxx).sqrt()
    } else {
        f64::NAN
    };
    (slope, intercept, se)
}

/// One orifice's result.
struct Row {
    orifice: f64,
    /// `young_modulus_scale` of the run over the shipped scene's.
    modulus_factor: f64,
    rate: f64,
    rate_se: f64,
    removed: f64,
    window: (f64, f64),
    clogged: bool,
    bulk_fraction: f64,
    time_step: f64,
    wall_s: f64,
}

impl Row {
    /// Whether the row is one of the fitted series (the shipped modulus).
    fn fitted(&self) -> bool {
        self.modulus_factor == 1.0
    }
}

/// The modulus check's orifice (the size only): the fill discharged through it with
/// E doubled and halved.
const CHECK_ORIFICE: f64 = 0.024;

/// Runs the fill and the orifices; writes `results.csv`, `fit.json` and the plot.
pub fn run(
    root: &Path,
    work: &Path,
    results: &Path,
    quick: bool,
    full: bool,
) -> Result<(), String> {
    let s = size(quick, full);
    let load = |name: &str| -> Result<Value, String> {
        let p = root.join("scenes").join(name);
        serde_json::from_str(
            &std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?,
        )
        .map_err(|e| e.to_string())
    };
    let (fill_base, base) = (load("bulk_hopper_fill.json")?, load("bulk_hopper.json")?);
    let tag = format!("n{}_w{:.0}", s.count, s.width * 1e3);
    let Some(fill) = run_variant(
        &work.join(format!("fill_{tag}")),
        &fill_scene(&fill_base, &s)?,
    )?
    else {
        return Ok(());
    };
    eprintln!("hopper fill {tag}: wall {:.0} s", fill.wall_s);
    let packing = fill.run_dir.join("packing.csv");
    let mut rows = Vec::new();
    let finish = |rows: &[Row]| write(&results.join("results.csv"), &csv(rows, &s, fill.wall_s));
    for &orifice in s.orifices {
        let scene = discharge_scene(&base, &s, &packing, orifice)?;
        let dir = work.join(format!("orifice_{tag}_{:.1}mm", orifice * 1e3));
        if let Some(row) = discharge(&dir, &scene, orifice, 1.0, results)? {
            rows.push(row);
            finish(&rows);
        }
    }
    if full {
        // E x 0.5 first (the cheaper: its step is 2^0.4 longer), E x 2 after it
        for factor in [0.5, 2.0] {
            let mut scene = discharge_scene(&base, &s, &packing, CHECK_ORIFICE)?;
            let scale = scene["young_modulus_scale"].as_f64().unwrap_or(1.0);
            scene["young_modulus_scale"] = json!(scale * factor);
            set_step_fraction(&mut scene, 0.1)?;
            let dir = work.join(format!(
                "orifice_{tag}_{:.1}mm_e{factor}",
                CHECK_ORIFICE * 1e3
            ));
            if let Some(row) = discharge(&dir, &scene, CHECK_ORIFICE, factor, results)? {
                rows.push(row);
                finish(&rows);
            }
        }
    }
    let fitted: Vec<Row> = rows.into_iter().filter(Row::fitted).collect();
    let fit = beverloo_fit(&fitted);
    write(
        &results.join("fit.json"),
        &serde_json::to_string_pretty(&fit).expect("json"),
    );
    eprintln!("hopper fit: {fit}");
    Ok(())
}

/// Runs one discharge (unless done) and reads its rate; `None` if not run (stop or shard).
/// Keeps the sink's series beside the results, named by orifice and, off the fitted series,
/// by modulus factor.
fn discharge(
    dir: &Path,
    scene: &Value,
    orifice: f64,
    modulus_factor: f64,
    results: &Path,
) -> Result<Option<Row>, String> {
    let Some(out) = run_variant(dir, scene)? else {
        return Ok(None);
    };
    let series = sink_series(&out.run_dir)?;
    let suffix = if modulus_factor == 1.0 {
        String::new()
    } else {
        format!("_e{modulus_factor}")
    };
    let sink_copy = results.join(format!("sink_{:.1}mm{suffix}.csv", orifice * 1e3));
    std::fs::create_dir_all(results).map_err(|e| e.to_string())?;
    std::fs::copy(out.run_dir.join("sink_outlet.csv"), &sink_copy)
        .map_err(|e| format!("{}: {e}", sink_copy.display()))?;
    let end = series.last().map(|p| p.0).unwrap_or(0.0);
    let window: Vec<(f64, f64)> = series
        .iter()
        .copied()
        .filter(|p| p.0 >= WINDOW_START)
        .collect();
    let (rate, _, rate_se) = fit_line(&window);
    // clogged: nothing left through the orifice over the last 0.05 s of the run
    let last_out = series.iter().rev().find(|p| p.0 <= end - 0.05).map(|p| p.1);
    let clogged = last_out.is_some_and(|m| series.last().is_some_and(|l| l.1 - m <= 0.0));
    let row = Row {
        orifice,
        modulus_factor,
        rate,
        rate_se,
        removed: out.bulk["sinks"][0]["removed"].as_f64().unwrap_or(f64::NAN),
        window: (WINDOW_START, end),
        clogged,
        bulk_fraction: second_half(&out.bulk, "bed")
            .and_then(|m| m["volume_fraction"].as_f64())
            .unwrap_or(f64::NAN),
        time_step: out.summary["time_step"].as_f64().unwrap_or(f64::NAN),
        wall_s: out.wall_s,
    };
    eprintln!(
        "hopper orifice {:.0} mm (E x {modulus_factor}): W {:.4} +- {:.4} kg/s, {} out, clogged {}, phi {:.3}, wall {:.0} s",
        orifice * 1e3, row.rate, row.rate_se, row.removed, row.clogged, row.bulk_fraction, row.wall_s
    );
    Ok(Some(row))
}

fn csv(rows: &[Row], s: &Size, fill_wall: f64) -> String {
    let mut t = format!(
        "# silo {} x {} mm, {} rods, r = {} mm, L/D = 2, rod length (tip to tip) {} mm; fill wall time {:.0} s\n",
        s.width * 1e3, s.width * 1e3, s.count, RADIUS * 1e3, ROD_LENGTH * 1e3, fill_wall
    );
    t.push_str("orifice_m,young_modulus_factor,orifice_over_d,orifice_over_rod_length,mass_rate_kg_s,mass_rate_se_kg_s,removed,window_start_s,window_end_s,clogged,bed_volume_fraction,time_step,wall_s\n");
    for r in rows {
        let _ = writeln!(
            t,
            "{},{},{},{},{},{},{},{},{},{},{},{:e},{:.1}",
            r.orifice,
            r.modulus_factor,
            r.orifice / DIAMETER,
            r.orifice / ROD_LENGTH,
            r.rate,
            r.rate_se,
            r.removed,
            r.window.0,
            r.window.1,
            r.clogged,
            r.bulk_fraction,
            r.time_step,
            r.wall_s
        );
    }
    t
}

/// W = C (D_o - k d)^b: for each k on a grid, C and b by least squares on the logs; the k of
/// the smallest residual. Also b with k = 1.5 held.
fn beverloo_fit(rows: &[Row]) -> Value {
    let flowing: Vec<&Row> = rows.iter().filter(|r| r.rate > 0.0 && !r.clogged).collect();
    if flowing.len() < 3 {
        return json!({ "error": "fewer than three flowing orifices" });
    }
    let fit_k = |k: f64| -> Option<(f64, f64, f64)> {
        let pts: Vec<(f64, f64)> = flowing
            .iter()
            .map(|r| ((r.orifice - k * DIAMETER).ln(), r.rate.ln()))
            .collect();
        if flowing.iter().any(|r| r.orifice - k * DIAMETER <= 0.0) {
            return None;
        }
        let (b, ln_c, _) = fit_line(&pts);
        let sse = pts.iter().map(|p| (p.1 - ln_c - b * p.0).powi(2)).sum();
        Some((b, ln_c.exp(), sse))
    };
    let kmax = flowing
        .iter()
        .map(|r| r.orifice)
        .fold(f64::INFINITY, f64::min)
        / DIAMETER;
    let mut best = (f64::NAN, f64::NAN, f64::NAN, f64::INFINITY);
    let mut k = 0.0;
    while k < kmax - 0.05 {
        if let Some((b, c, sse)) = fit_k(k) {
            if sse < best.3 {
                best = (k, b, c, sse);
            }
        }
        k += 0.01;
    }
    let held = fit_k(1.5);
    let rho_b = mean_sd(
        &flowing
            .iter()
            .map(|r| r.bulk_fraction * DENSITY)
            .collect::<Vec<_>>(),
    )
    .0;
    json!({
        "law": "W = C (D_o - k d)^b, d the rod diameter",
        "k": best.0, "b": best.1, "C": best.2, "sum_sq_log_residual": best.3,
        "b_with_k_1_5": held.map(|h| h.0), "C_with_k_1_5": held.map(|h| h.1),
        "beverloo_c_with_b_2_5_k_1_5": flowing.iter().map(|r| r.rate / (rho_b * G.sqrt() * (r.orifice - 1.5 * DIAMETER).powf(2.5))).sum::<f64>() / flowing.len() as f64,
        "bulk_density_kg_m3": rho_b,
        "orifices_fitted": flowing.len(),
        "clogged": rows.iter().filter(|r| r.clogged).map(|r| r.orifice).collect::<Vec<_>>(),
    })
}
