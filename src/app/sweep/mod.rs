//! Ensembles of runs: a sweep file names a base scene, what to vary in it (values addressed by
//! JSON pointers, as lists, grids or seeded space-filling samples), repetitions with seeded
//! perturbations, and the metrics to collect; `rapier-rods sweep` expands it into one folder
//! per variant, runs them (each in its own process, locally or as HyperQueue tasks) and
//! collects a manifest. The format and the commands are documented in `docs/sweeps.md`.
//!
//! One concern per file: [`pointer`](mod@pointer) (JSON pointers with `*`),
//! [`file`](mod@file) (the sweep file and its checks), [`sample`] (Latin hypercube, Sobol),
//! [`plan`] (expansion and validation of every variant), [`folder`] (the folder layout and
//! completion markers), [`runner`] (running variants), [`manifest`] (collecting), [`metrics`]
//! (summary and trajectory measures), [`spread`] (which axis moves a metric most).

pub mod file;
pub mod folder;
pub mod manifest;
pub mod metrics;
pub mod plan;
pub mod pointer;
pub mod runner;
pub mod sample;
pub mod spread;

use crate::app::output::OutputError;
use file::SweepDef;
use manifest::Collected;
use plan::Plan;
use std::path::{Path, PathBuf};

/// Errors of sweeps; each names the file, field, variant or folder at fault.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A file could not be read or written.
    #[error("{}: {source}", .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A JSON file could not be parsed (syntax, unknown or missing field, wrong type).
    #[error("{}: {message}", .path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the field path.
        message: String,
    },
    /// A field of a sweep or calibration file has a bad value.
    #[error("{field}{}{message}", if .message.starts_with('=') || .message.starts_with('(') { " " } else { ": " })]
    Field {
        /// The field (`factors[1].pointer`).
        field: String,
        /// The value and what is wrong with it.
        message: String,
    },
    /// A variant's scene is refused.
    #[error("variant {id} ({params}): {message}")]
    Variant {
        /// The variant id.
        id: String,
        /// Its parameters.
        params: String,
        /// What the scene refuses.
        message: String,
    },
    /// The sweep folder does not match the sweep, or a variant's folder is unusable.
    #[error("{}: {message}", .path.display())]
    Folder {
        /// The file or folder.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// An output file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Some variants did not finish (the manifest is written and lists them).
    #[error("{failed} failed, {pending} not run and {metric_errors} with unreadable metrics, of {total} variants (see {}); first: {first}", .manifest.display())]
    Unfinished {
        /// Variants that failed.
        failed: usize,
        /// Variants not run.
        pending: usize,
        /// Variants whose metrics could not be read.
        metric_errors: usize,
        /// All variants.
        total: usize,
        /// The manifest.
        manifest: PathBuf,
        /// The first problem: id and error.
        first: String,
    },
}

/// What `rapier-rods sweep` does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Prepare, run what is unfinished, collect.
    Run,
    /// Only make the folders and `pending.txt`.
    Prepare,
    /// Only build the manifest from the folders.
    Collect,
}

/// Options of `rapier-rods sweep`.
#[derive(Clone, Copy, Debug)]
pub struct SweepOptions {
    /// What to do.
    pub mode: Mode,
    /// Variants run at once.
    pub jobs: usize,
    /// Run failed variants again.
    pub retry_failed: bool,
    /// A line per variant on stderr.
    pub progress: bool,
}

/// What a sweep did.
#[derive(Clone, Debug)]
pub struct SweepReport {
    /// Variants in the sweep.
    pub total: usize,
    /// Variants to run (run with [`Mode::Run`], listed in `pending.txt` with
    /// [`Mode::Prepare`]).
    pub to_run: Vec<String>,
    /// The collected manifest (not with [`Mode::Prepare`]).
    pub collected: Option<Collected>,
}

/// Loads and expands a sweep file, checking every variant.
pub fn load_plan(path: &Path) -> Result<Plan, SweepError> {
    Plan::expand(SweepDef::load(path)?)
}

/// Collects the folder into `manifest.csv`, `timings.csv` and `spread.md`; an
/// [`SweepError::Unfinished`] if some variant is not done (after writing them).
pub fn collect_into(plan: &Plan, dir: &Path) -> Result<Collected, SweepError> {
    let collected = manifest::collect(plan, dir);
    manifest::write(plan, &collected, dir)?;
    spread::write(plan, &collected, dir)?;
    if let Some(row) = collected.first_problem() {
        return Err(SweepError::Unfinished {
            failed: collected.count("failed"),
            pending: collected.count("pending"),
            metric_errors: collected.count("metric_error"),
            total: collected.rows.len(),
            manifest: dir.join(manifest::MANIFEST),
            first: format!("{} {}: {}", row.id, row.status, row.error),
        });
    }
    Ok(collected)
}

/// Runs a prepared plan's unfinished variants locally and collects.
pub fn run_plan(plan: &Plan, dir: &Path, options: SweepOptions) -> Result<SweepReport, SweepError> {
    if dir.exists() && !dir.is_dir() {
        return Err(SweepError::Folder {
            path: dir.to_path_buf(),
            message: "--out is not a folder".to_string(),
        });
    }
    if options.mode == Mode::Collect && !dir.join(folder::VARIANTS).is_dir() {
        return Err(SweepError::Folder {
            path: dir.to_path_buf(),
            message: "holds no sweep (no variants/ folder): run the sweep, or --prepare, first"
                .to_string(),
        });
    }
    let to_run = folder::prepare(plan, dir, options.retry_failed)?;
    let total = plan.variants.len();
    if options.mode == Mode::Prepare {
        return Ok(SweepReport {
            total,
            to_run,
            collected: None,
        });
    }
    if options.mode == Mode::Run && !to_run.is_empty() {
        if options.progress {
            eprintln!(
                "{} of {total} variants to run, {} at a time ({} finished earlier)",
                to_run.len(),
                options.jobs.min(to_run.len()),
                total - to_run.len()
            );
        }
        runner::run_local(
            dir,
            &to_run,
            runner::LocalOptions {
                jobs: options.jobs,
                progress: options.progress,
            },
        )?;
    }
    let collected = collect_into(plan, dir)?;
    Ok(SweepReport {
        total,
        to_run,
        collected: Some(collected),
    })
}

/// `rapier-rods sweep SWEEP.json --out DIR`: checks every variant before anything runs, then
/// prepares, runs or collects as `options.mode` says.
pub fn sweep(path: &Path, dir: &Path, options: SweepOptions) -> Result<SweepReport, SweepError> {
    let plan = load_plan(path)?;
    run_plan(&plan, dir, options)
}
