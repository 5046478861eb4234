//! Collecting a sweep from its folders: `manifest.csv` (one row per variant in id order: the
//! id, every parameter, the status, the error, the metrics) and `timings.csv` (who ran what,
//! how long). The manifest holds nothing that depends on which worker ran a variant, when, or
//! in which order: rows sorted by id, numbers in their shortest round-trip form, no times of
//! day and no paths. Timings go to their own file for that reason.

use super::folder::{self, State, Status};
use super::metrics::Trajectory;
use super::plan::{value_text, Plan};
use super::SweepError;
use crate::app::output::{fmt_num, write_atomic};
use serde_json::Value;
use std::collections::BTreeSet;
use std::path::Path;

/// The manifest's file name.
pub const MANIFEST: &str = "manifest.csv";
/// The timings' file name.
pub const TIMINGS: &str = "timings.csv";

/// One variant's row.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The variant id.
    pub id: String,
    /// Parameters, as the manifest writes them.
    pub params: Vec<String>,
    /// `done`, `failed`, `pending` or `metric_error`.
    pub status: &'static str,
    /// Why it failed, or which metric could not be read.
    pub error: String,
    /// The metrics (`None`: empty cell).
    pub metrics: Vec<Option<f64>>,
    /// The marker, if the variant ran.
    pub marker: Option<Status>,
}

/// A collected sweep.
#[derive(Clone, Debug)]
pub struct Collected {
    /// Rows in id order.
    pub rows: Vec<Row>,
}

impl Collected {
    /// Variants with this status.
    pub fn count(&self, status: &str) -> usize {
        self.rows.iter().filter(|r| r.status == status).count()
    }

    /// The first row that is not `done`.
    pub fn first_problem(&self) -> Option<&Row> {
        self.rows.iter().find(|r| r.status != "done")
    }
}

/// Reads the metrics of a finished variant, or the first error among them.
fn metrics_of(plan: &Plan, dir: &Path) -> Result<Vec<Option<f64>>, String> {
    let run = dir.join(folder::RUN);
    let summary_path = run.join("summary.json");
    let summary: Value = if plan.def.metrics.iter().any(|m| m.column().is_none()) {
        let text = std::fs::read_to_string(&summary_path)
            .map_err(|e| format!("cannot read {}: {e}", summary_path.display()))?;
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", summary_path.display()))?
    } else {
        Value::Null
    };
    let columns: BTreeSet<String> = plan
        .def
        .metrics
        .iter()
        .filter_map(|m| m.column().map(str::to_string))
        .collect();
    let trajectory = if columns.is_empty() {
        Trajectory::default()
    } else {
        let columns: Vec<String> = columns.into_iter().collect();
        Trajectory::read(&run.join("trajectory.csv"), &plan.def.trajectory, &columns)?
    };
    plan.def
        .metrics
        .iter()
        .map(|m| m.evaluate(&summary, &trajectory))
        .collect()
}

/// Reads every variant's folder into a row (relative paths in messages: `run/summary.json`).
pub fn collect(plan: &Plan, dir: &Path) -> Collected {
    let rows = plan
        .variants
        .iter()
        .map(|v| {
            let vdir = folder::variant_dir(dir, &v.id);
            let params = v.params.iter().map(value_text).collect();
            let empty = vec![None; plan.def.metrics.len()];
            let (status, error, metrics, marker) = match folder::state(&vdir) {
                State::Pending => ("pending", String::new(), empty, None),
                State::Failed(s) => (
                    "failed",
                    s.error.clone().unwrap_or_default(),
                    empty,
                    Some(s),
                ),
                State::Done(s) => match metrics_of(plan, &vdir) {
                    Ok(m) => ("done", String::new(), m, Some(s)),
                    Err(e) => {
                        // Paths relative to the variant's folder, as the run's own are.
                        let e = e.replace(&format!("{}/", vdir.display()), "");
                        ("metric_error", e, empty, Some(s))
                    }
                },
            };
            Row {
                id: v.id.clone(),
                params,
                status,
                error,
                metrics,
                marker,
            }
        })
        .collect();
    Collected { rows }
}

fn csv_text(header: Vec<String>, rows: Vec<Vec<String>>) -> Result<Vec<u8>, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(&header).map_err(|e| e.to_string())?;
    for r in rows {
        w.write_record(&r).map_err(|e| e.to_string())?;
    }
    w.into_inner().map_err(|e| e.to_string())
}

/// Writes `manifest.csv` and `timings.csv` into the sweep folder, each whole.
pub fn write(plan: &Plan, collected: &Collected, dir: &Path) -> Result<(), SweepError> {
    let mut header = vec!["variant".to_string()];
    header.extend(plan.columns.iter().cloned());
    header.extend(["status".to_string(), "error".to_string()]);
    header.extend(plan.def.metrics.iter().map(|m| m.name.clone()));
    let rows = collected
        .rows
        .iter()
        .map(|r| {
            let mut cells = vec![r.id.clone()];
            cells.extend(r.params.iter().cloned());
            cells.extend([r.status.to_string(), r.error.clone()]);
            cells.extend(r.metrics.iter().map(|m| m.map(fmt_num).unwrap_or_default()));
            cells
        })
        .collect();
    write_table(&dir.join(MANIFEST), header, rows)?;
    let header = [
        "variant",
        "status",
        "wall_time_s",
        "host",
        "finished_unix_s",
    ]
    .map(String::from)
    .to_vec();
    let rows = collected
        .rows
        .iter()
        .map(|r| {
            let (wall, host, end) = match &r.marker {
                Some(s) => (
                    fmt_num(s.wall_time_s),
                    s.host.clone(),
                    format!("{:.3}", s.finished_unix_s),
                ),
                None => Default::default(),
            };
            vec![r.id.clone(), r.status.to_string(), wall, host, end]
        })
        .collect();
    write_table(&dir.join(TIMINGS), header, rows)
}

fn write_table(path: &Path, header: Vec<String>, rows: Vec<Vec<String>>) -> Result<(), SweepError> {
    let bytes = csv_text(header, rows).map_err(|message| SweepError::Folder {
        path: path.to_path_buf(),
        message,
    })?;
    write_atomic(path, |w| w.write_all(&bytes)).map_err(SweepError::from)
}
