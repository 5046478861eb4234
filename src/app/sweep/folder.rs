//! The sweep folder: one folder per variant under `variants/`, each holding `scene.json` and
//! `variant.json` (written when the sweep is prepared), the run's files under `run/`, its
//! output under `run.log`, and `status.json`, the completion marker, written last and whole
//! (temporary name, then rename) once the run has ended. A variant is finished when its
//! marker says `done`, failed when it says `failed`, and pending otherwise (never run, or
//! interrupted: a run killed midway leaves no marker).

use super::plan::{Plan, Variant};
use super::SweepError;
use crate::app::output::write_atomic;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The variants' folder inside a sweep folder.
pub const VARIANTS: &str = "variants";
/// A variant's scene.
pub const SCENE: &str = "scene.json";
/// A variant's description: id, law, parameters.
pub const VARIANT: &str = "variant.json";
/// The completion marker.
pub const STATUS: &str = "status.json";
/// The run's output folder inside a variant's folder.
pub const RUN: &str = "run";
/// The run's standard output and error.
pub const LOG: &str = "run.log";
/// The list of variant folders to run, written by `--prepare`.
pub const PENDING: &str = "pending.txt";

/// What `variant.json` holds.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct VariantInfo {
    /// The id.
    pub id: String,
    /// `paper` or `rapier`.
    pub law: String,
    /// The manifest parameters, in column order: `[name, value]`.
    pub params: Vec<(String, Value)>,
}

/// What `status.json` holds.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Status {
    /// `done` or `failed`.
    pub status: String,
    /// Why it failed (the run's own error line, or how it ended).
    #[serde(default)]
    pub error: Option<String>,
    /// The run's exit code, if it exited.
    #[serde(default)]
    pub exit_code: Option<i32>,
    /// Wall time of the run (s).
    pub wall_time_s: f64,
    /// Host that ran it.
    #[serde(default)]
    pub host: String,
    /// When it ended (s since 1970).
    #[serde(default)]
    pub finished_unix_s: f64,
}

/// The state of a variant's folder.
#[derive(Clone, Debug, PartialEq)]
pub enum State {
    /// No marker: never run or interrupted.
    Pending,
    /// Ran to the end.
    Done(Status),
    /// Ran and failed.
    Failed(Status),
}

/// A variant's folder.
pub fn variant_dir(sweep_dir: &Path, id: &str) -> PathBuf {
    sweep_dir.join(VARIANTS).join(id)
}

fn io(path: &Path, source: std::io::Error) -> SweepError {
    SweepError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn pretty(v: &impl Serialize) -> String {
    let mut s = serde_json::to_string_pretty(v).unwrap_or_default();
    s.push('\n');
    s
}

/// Reads a variant's marker.
pub fn state(dir: &Path) -> State {
    let Ok(text) = std::fs::read_to_string(dir.join(STATUS)) else {
        return State::Pending;
    };
    match serde_json::from_str::<Status>(&text) {
        Ok(s) if s.status == "done" => State::Done(s),
        Ok(s) if s.status == "failed" => State::Failed(s),
        // Markers are written whole, so this is a hand-edited file: run the variant again.
        _ => State::Pending,
    }
}

/// Writes a variant's marker, whole.
pub fn write_status(dir: &Path, status: &Status) -> Result<(), SweepError> {
    let text = pretty(status);
    write_atomic(&dir.join(STATUS), |w| w.write_all(text.as_bytes())).map_err(SweepError::from)
}

/// Reads a variant's description.
pub fn read_info(dir: &Path) -> Result<VariantInfo, SweepError> {
    let path = dir.join(VARIANT);
    super::file::read_json(&path)
}

/// Writes `content` to `path` unless the file holds it already; a file with other content
/// means the sweep changed since the folder was made, and is refused.
fn write_once(path: &Path, content: &str, sweep: &Path) -> Result<(), SweepError> {
    match std::fs::read_to_string(path) {
        Ok(old) if old == content => Ok(()),
        Ok(_) => Err(SweepError::Folder {
            path: path.to_path_buf(),
            message: format!(
                "differs from what {} gives now: the sweep changed since this folder was \
                 made; use a new --out folder (or delete this one)",
                sweep.display()
            ),
        }),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            write_atomic(path, |w| w.write_all(content.as_bytes())).map_err(SweepError::from)
        }
        Err(e) => Err(io(path, e)),
    }
}

fn info(plan: &Plan, v: &Variant) -> VariantInfo {
    VariantInfo {
        id: v.id.clone(),
        law: plan.def.law.name().to_string(),
        params: plan
            .columns
            .iter()
            .cloned()
            .zip(v.params.iter().cloned())
            .collect(),
    }
}

/// Makes (or checks) every variant's folder, and returns the ids to run: the pending ones,
/// and the failed ones too with `retry_failed`, in id order. Also writes `pending.txt` (their
/// folders, one a line) for drivers such as HyperQueue's.
pub fn prepare(plan: &Plan, dir: &Path, retry_failed: bool) -> Result<Vec<String>, SweepError> {
    let variants = dir.join(VARIANTS);
    std::fs::create_dir_all(&variants).map_err(|e| io(&variants, e))?;
    let known: BTreeSet<&str> = plan.variants.iter().map(|v| v.id.as_str()).collect();
    let entries = std::fs::read_dir(&variants).map_err(|e| io(&variants, e))?;
    for entry in entries {
        let entry = entry.map_err(|e| io(&variants, e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if !name.starts_with('.') && !known.contains(name.as_str()) {
            return Err(SweepError::Folder {
                path: entry.path(),
                message: format!(
                    "is not a variant of {} ({} variants): the sweep changed since this folder \
                     was made; use a new --out folder",
                    plan.def.path.display(),
                    plan.variants.len()
                ),
            });
        }
    }
    let mut to_run = Vec::new();
    for v in &plan.variants {
        let vdir = variant_dir(dir, &v.id);
        // variant.json first: a folder whose scene.json exists is complete.
        write_once(&vdir.join(VARIANT), &pretty(&info(plan, v)), &plan.def.path)?;
        write_once(&vdir.join(SCENE), &pretty(&v.scene), &plan.def.path)?;
        match state(&vdir) {
            State::Done(_) => {}
            State::Failed(_) if !retry_failed => {}
            _ => to_run.push(v.id.clone()),
        }
    }
    let list: String = to_run
        .iter()
        .map(|id| format!("{}\n", variant_dir(dir, id).display()))
        .collect();
    write_atomic(&dir.join(PENDING), |w| w.write_all(list.as_bytes()))?;
    Ok(to_run)
}
