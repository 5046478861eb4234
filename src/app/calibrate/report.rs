//! What a calibration writes into its folder: `calibration.json` (fitted values, standard
//! uncertainties, covariance and correlation, residual scatter, runs), `calibration.md` (the
//! same as a table), `fit_x.png` (measured against fitted positions over time),
//! `objective.png` (rms residual of every run against each parameter, with the Gauss-Newton
//! parabola) and, for two parameters, `objective_map.png` (the runs over the parameter plane,
//! the fit and its 1σ and 2σ ellipses, whole and zoomed).

use super::evaluate::Evaluator;
use super::file::Calibration;
use super::fit::FitResult;
use super::measured::{Observation, AXES};
use super::plots::{fit_color, heat, scatter_panels, ScatterPanel};
use crate::app::output::{palette, write_atomic, Series};
use crate::app::sweep::folder;
use crate::app::sweep::metrics::{Trajectory, TrajectoryColumns};
use crate::app::sweep::SweepError;
use serde_json::json;
use std::path::{Path, PathBuf};

/// The files a calibration writes.
pub const FILES: [&str; 3] = ["calibration.json", "calibration.md", "fit_x.png"];

/// Writes the report files; returns their paths.
pub fn write(
    cal: &Calibration,
    observations: &[Observation],
    fit: &FitResult,
    ev: &Evaluator,
    out: &Path,
) -> Result<Vec<PathBuf>, SweepError> {
    let mut written = Vec::new();
    let runs = ev.history.len();
    let rel = |p: &Path| p.strip_prefix(out).unwrap_or(p).display().to_string();
    let rms = (fit.best.sse / fit.observations as f64).sqrt();
    let params: Vec<_> = (cal.parameters.iter().enumerate())
        .map(|(i, p)| {
            json!({
                "name": p.name,
                "pointer": p.pointer.to_string(),
                "value": fit.theta[i],
                "sigma": fit.sigma[i],
                "bounds": [p.low, p.high],
            })
        })
        .collect();
    let report = json!({
        "parameters": params,
        "covariance": fit.covariance,
        "correlation": fit.correlation,
        "observations": fit.observations,
        "sse_m2": fit.best.sse,
        "rms_residual_m": rms,
        "residual_sd_m": fit.residual_sd,
        "iterations": fit.iterations,
        "converged": fit.converged,
        "runs": runs,
        "best_run": rel(&fit.best.folder),
    });
    let path = out.join(FILES[0]);
    let text = serde_json::to_string_pretty(&report).unwrap_or_default() + "\n";
    write_atomic(&path, |w| w.write_all(text.as_bytes()))?;
    written.push(path);

    let mut md = format!(
        "# Calibration\n\n`{}` against `{}`: {} observations, {runs} runs, {} Gauss-Newton \
         iterations ({}).\n\n| parameter | pointer | fitted | σ (1 sd) | bounds |\n|---|---|---:|---:|---|\n",
        cal.path.display(),
        cal.measured.display(),
        fit.observations,
        fit.iterations,
        if fit.converged { "converged" } else { "stopped at the iteration limit" }
    );
    for (i, p) in cal.parameters.iter().enumerate() {
        md.push_str(&format!(
            "| {} | `{}` | {:.6} | {:.2e} | [{}, {}] |\n",
            p.name, p.pointer, fit.theta[i], fit.sigma[i], p.low, p.high
        ));
    }
    md.push_str(&format!(
        "\nResidual rms {:.3e} m, residual standard deviation s = sqrt(SSE / (n - p)) = {:.3e} m. \
         The uncertainty is s² (JᵀJ)⁻¹ at the optimum.\n",
        rms, fit.residual_sd
    ));
    if cal.parameters.len() > 1 {
        md.push_str("\nCorrelation:\n\n|  |");
        for p in &cal.parameters {
            md.push_str(&format!(" {} |", p.name));
        }
        md.push_str(&format!(
            "\n|---|{}\n",
            "---:|".repeat(cal.parameters.len())
        ));
        for (a, p) in cal.parameters.iter().enumerate() {
            md.push_str(&format!("| {} |", p.name));
            for b in 0..cal.parameters.len() {
                md.push_str(&format!(" {:.3} |", fit.correlation[a][b]));
            }
            md.push('\n');
        }
    }
    let path = out.join(FILES[1]);
    write_atomic(&path, |w| w.write_all(md.as_bytes()))?;
    written.push(path);

    written.push(plot_fit(cal, observations, fit, out)?);
    written.push(plot_objective(cal, fit, ev, out)?);
    if cal.parameters.len() == 2 {
        written.push(plot_map(cal, fit, ev, out)?);
    }
    Ok(written)
}

fn plot_fit(
    cal: &Calibration,
    observations: &[Observation],
    fit: &FitResult,
    out: &Path,
) -> Result<PathBuf, SweepError> {
    let t = &cal.trajectory;
    let columns = [t.x.clone(), t.y.clone(), t.z.clone()];
    let trajectory = Trajectory::read(
        &fit.best.folder.join(folder::RUN).join("trajectory.csv"),
        &TrajectoryColumns {
            time: t.time.clone(),
            rod: t.rod.clone(),
        },
        &columns,
    )
    .map_err(|message| SweepError::Folder {
        path: fit.best.folder.clone(),
        message,
    })?;
    let mut panels = Vec::new();
    for (axis, name) in AXES.iter().enumerate() {
        let mut rods: Vec<usize> = observations
            .iter()
            .filter(|o| o.axis == axis)
            .map(|o| o.rod)
            .collect();
        rods.dedup();
        rods.sort();
        rods.dedup();
        if rods.is_empty() {
            continue;
        }
        let mut panel = ScatterPanel {
            title: format!("{name}: measured (dots) and fitted (line)"),
            x_label: "time t (s)".into(),
            y_label: format!("{name} (mm)"),
            dots: Vec::new(),
            lines: Vec::new(),
        };
        for (k, rod) in rods.iter().enumerate() {
            let c = palette(k);
            let pale = (c.0 / 2 + 127, c.1 / 2 + 127, c.2 / 2 + 127);
            panel.dots.extend(
                observations
                    .iter()
                    .filter(|o| o.axis == axis && o.rod == *rod)
                    .map(|o| (o.time, o.value * 1e3, pale)),
            );
            if let Ok((ts, xs)) = trajectory.series(*rod, &columns[axis]) {
                panel.lines.push(Series {
                    label: format!("rod {rod}, fitted"),
                    points: ts.iter().zip(xs).map(|(t, x)| (*t, x * 1e3)).collect(),
                    color: c,
                    dashed: false,
                });
            }
        }
        panels.push(panel);
    }
    let fitted: Vec<String> = (cal.parameters.iter().zip(&fit.theta).zip(&fit.sigma))
        .map(|((p, v), s)| format!("{} = {v:.4} ± {s:.4}", p.name))
        .collect();
    let path = out.join(FILES[2]);
    scatter_panels(
        &path,
        &format!("measured against fitted: {}", fitted.join(", ")),
        &panels,
    )?;
    Ok(path)
}

fn plot_objective(
    cal: &Calibration,
    fit: &FitResult,
    ev: &Evaluator,
    out: &Path,
) -> Result<PathBuf, SweepError> {
    let n = fit.observations as f64;
    let panels = (cal.parameters.iter().enumerate())
        .map(|(i, p)| {
            // Along parameter i through the optimum, the Gauss-Newton model of the objective
            // is SSE* + (θ - θ*)² (JᵀJ)_ii.
            let curvature: f64 = fit.jacobian[i].iter().map(|d| d * d).sum();
            let parabola = (0..=100)
                .map(|k| {
                    let x = p.at(k as f64 / 100.0);
                    let d = x - fit.theta[i];
                    (x, ((fit.best.sse + d * d * curvature) / n).sqrt() * 1e3)
                })
                .collect();
            let mut dots: Vec<(f64, f64, (u8, u8, u8))> = ev
                .history
                .iter()
                .filter(|e| e.sse.is_finite())
                .map(|e| (e.theta[i], (e.sse / n).sqrt() * 1e3, (110, 110, 110)))
                .collect();
            dots.push((fit.theta[i], (fit.best.sse / n).sqrt() * 1e3, fit_color()));
            ScatterPanel {
                title: format!("{}: every run (grey), fit (red)", p.name),
                x_label: p.name.clone(),
                y_label: "rms residual (mm)".into(),
                dots,
                lines: vec![Series {
                    label: "Gauss-Newton model through the fit".into(),
                    points: parabola,
                    color: palette(0),
                    dashed: true,
                }],
            }
        })
        .collect::<Vec<_>>();
    let path = out.join("objective.png");
    scatter_panels(&path, "the objective over the parameters", &panels)?;
    Ok(path)
}

fn plot_map(
    cal: &Calibration,
    fit: &FitResult,
    ev: &Evaluator,
    out: &Path,
) -> Result<PathBuf, SweepError> {
    let n = fit.observations as f64;
    let finite: Vec<_> = ev.history.iter().filter(|e| e.sse.is_finite()).collect();
    let logs: Vec<f64> = finite.iter().map(|e| (e.sse / n).sqrt().log10()).collect();
    let (lo, hi) = logs
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(*v), b.max(*v)));
    let dots: Vec<(f64, f64, (u8, u8, u8))> = finite
        .iter()
        .zip(&logs)
        .map(|(e, l)| {
            (
                e.theta[0],
                e.theta[1],
                heat((l - lo) / (hi - lo).max(1e-12)),
            )
        })
        .collect();
    // Ellipses θ* + k L (cos a, sin a) with Cov = L Lᵀ (2 x 2 Cholesky).
    let c = &fit.covariance;
    let l00 = c[0][0].sqrt();
    let l10 = c[1][0] / l00;
    let l11 = (c[1][1] - l10 * l10).max(0.0).sqrt();
    let ellipse = |k: f64| -> Vec<(f64, f64)> {
        (0..=120)
            .map(|s| {
                let a = s as f64 / 120.0 * std::f64::consts::TAU;
                let (u, v) = (k * a.cos(), k * a.sin());
                (fit.theta[0] + l00 * u, fit.theta[1] + l10 * u + l11 * v)
            })
            .collect()
    };
    let lines = vec![
        Series {
            label: "1σ".into(),
            points: ellipse(1.0),
            color: fit_color(),
            dashed: false,
        },
        Series {
            label: "2σ".into(),
            points: ellipse(2.0),
            color: fit_color(),
            dashed: true,
        },
    ];
    let (x, y) = (&cal.parameters[0], &cal.parameters[1]);
    let mut fitted = dots.clone();
    fitted.push((fit.theta[0], fit.theta[1], (0, 0, 0)));
    let whole = ScatterPanel {
        title: "every run, coloured by log rms (blue low, red high)".into(),
        x_label: x.name.clone(),
        y_label: y.name.clone(),
        dots: fitted.clone(),
        lines: lines.clone(),
    };
    let (sx, sy) = (6.0 * fit.sigma[0], 6.0 * fit.sigma[1]);
    let near: Vec<_> = fitted
        .into_iter()
        .filter(|d| (d.0 - fit.theta[0]).abs() < sx && (d.1 - fit.theta[1]).abs() < sy)
        .collect();
    let zoom = ScatterPanel {
        title: "near the fit (black), ±6σ".into(),
        x_label: x.name.clone(),
        y_label: y.name.clone(),
        dots: near,
        lines,
    };
    let path = out.join("objective_map.png");
    scatter_panels(
        &path,
        "the objective over the parameter plane",
        &[whole, zoom],
    )?;
    Ok(path)
}
