//! Pictures and tables of finished runs: a run's x history, and the comparison of several
//! runs (`rapier-rods compare`).

use super::RunResult;
use crate::app::output::{self, plot_lines, OutputError, Series};
use crate::world::ContactModel;
use std::path::{Path, PathBuf};

/// `x_history.png`: x of every rod against time, as in the paper's Fig 10.
pub fn plot_x_history(path: &Path, run: &RunResult, title: &str) -> Result<(), OutputError> {
    let series = x_series(run, "");
    plot_lines(
        path,
        &format!(
            "{title}: x of each rod, {} contacts",
            model_name(run.summary.model)
        ),
        "time t (s)",
        "x down the chute (mm)",
        &series,
    )
}

/// The x histories of a run as plot series (mm), labelled `prefix rodN`, fixed rods grey.
pub fn x_series(run: &RunResult, prefix: &str) -> Vec<Series> {
    run.x
        .iter()
        .enumerate()
        .map(|(i, xs)| Series {
            label: format!(
                "{prefix}rod {i}{}",
                if run.fixed[i] { " (fixed)" } else { "" }
            ),
            points: run
                .times
                .iter()
                .zip(xs)
                .map(|(t, x)| (*t, x * 1e3))
                .collect(),
            color: if run.fixed[i] {
                (128, 128, 128)
            } else {
                output::palette(i)
            },
            dashed: false,
        })
        .collect()
}

/// One run of a comparison: a label (scene and model) and its result.
pub struct LabelledRun {
    /// Short label, e.g. `brass_a/paper`.
    pub label: String,
    /// The result.
    pub run: RunResult,
}

/// Writes the side-by-side pictures and the table of a set of runs into `dir`:
/// `laws_<scene>.png` (each scene run under both models: the paper's laws solid, rapier's
/// dashed), `paper_runs.png` (every run under the paper's laws, e.g. brass against acrylic as
/// in Fig 10b), and `comparison.md` (final positions, time to reach the fixed rods, wall time).
/// Returns the paths written.
pub fn write_comparison(dir: &Path, runs: &[LabelledRun]) -> Result<Vec<PathBuf>, OutputError> {
    std::fs::create_dir_all(dir).map_err(|source| OutputError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut written = Vec::new();
    let mut scenes: Vec<&str> = runs.iter().map(|r| r.run.summary.scene.as_str()).collect();
    scenes.dedup();
    for (si, scene) in scenes.iter().enumerate() {
        let of_scene: Vec<&LabelledRun> = runs
            .iter()
            .filter(|r| r.run.summary.scene == *scene)
            .collect();
        if of_scene.len() < 2 {
            continue;
        }
        let mut series = Vec::new();
        for r in &of_scene {
            let dashed = r.run.summary.model == ContactModel::Rapier;
            for mut s in x_series(&r.run, &format!("{}: ", model_name(r.run.summary.model))) {
                s.dashed = dashed;
                series.push(s);
            }
        }
        let path = dir.join(format!("laws_{}.png", short_label(&of_scene[0].label, si)));
        plot_lines(
            &path,
            &format!(
                "{}: paper's laws (solid), stock rapier (dashed)",
                of_scene[0].label.split('/').next().unwrap_or(scene)
            ),
            "time t (s)",
            "x down the chute (mm)",
            &series,
        )?;
        written.push(path);
    }
    let paper: Vec<&LabelledRun> = runs
        .iter()
        .filter(|r| r.run.summary.model == ContactModel::Paper)
        .collect();
    if paper.len() > 1 {
        let mut series = Vec::new();
        for (k, r) in paper.iter().enumerate() {
            for mut s in x_series(&r.run, &format!("{}: ", r.label)) {
                s.dashed = k % 2 == 1;
                series.push(s);
            }
        }
        let path = dir.join("paper_runs.png");
        let title = if paper.len() == 2 {
            format!(
                "paper's laws: {} (solid) against {} (dashed)",
                paper[0].label, paper[1].label
            )
        } else {
            "paper's laws: every run (solid and dashed alternate between runs)".to_string()
        };
        plot_lines(
            &path,
            &title,
            "time t (s)",
            "x down the chute (mm)",
            &series,
        )?;
        written.push(path);
    }
    let table = comparison_table(runs);
    let path = dir.join("comparison.md");
    output::write_atomic(&path, |w| w.write_all(table.as_bytes()))?;
    written.push(path);
    Ok(written)
}

fn model_name(model: ContactModel) -> &'static str {
    match model {
        ContactModel::Paper => "paper",
        ContactModel::Rapier => "rapier",
    }
}

fn short_label(label: &str, index: usize) -> String {
    let base = label.split('/').next().unwrap_or("");
    if base.is_empty() {
        format!("scene{index}")
    } else {
        base.chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '_' {
                    c
                } else {
                    '_'
                }
            })
            .collect()
    }
}

/// The comparison table (markdown).
pub fn comparison_table(runs: &[LabelledRun]) -> String {
    let mut s = String::from(
        "| run | steps | time step (s) | wall time (s) | wall s per simulated s | final x of the free rods (mm) | first touch of a fixed rod (s) | largest overlap (m) | energy start -> end (J) |\n|---|---:|---:|---:|---:|---|---|---:|---|\n",
    );
    for r in runs {
        let m = &r.run.summary;
        let free_x: Vec<String> = m
            .final_positions
            .iter()
            .zip(&r.run.fixed)
            .filter(|(_, &f)| !f)
            .map(|(p, _)| format!("{:.1}", p[0] * 1e3))
            .collect();
        let touch: Vec<String> = m
            .time_to_reach_fixed
            .iter()
            .map(|t| t.map_or("-".to_string(), |t| format!("{t:.3}")))
            .collect();
        s.push_str(&format!(
            "| {} | {} | {:.3e} | {:.2} | {:.2} | {} | {} | {:.2e} | {:.4e} -> {:.4e} |\n",
            r.label,
            m.steps,
            m.time_step,
            m.wall_time_s,
            m.wall_time_per_simulated_second,
            free_x.join(", "),
            touch.join(", "),
            m.largest_overlap,
            m.energy_start,
            m.energy_end
        ));
    }
    s
}
