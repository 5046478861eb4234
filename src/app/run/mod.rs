//! Running a scene: the stepping loop ([`run_scene`], [`resume_run`]) drives the run's
//! [`Action`]s (pours, sinks) before every step and its [`Recorder`]s (tables, frames,
//! plots, statistics) after it, with the [`guards`] checking every step, periodic
//! [checkpoints](checkpoint) and clean stops on SIGINT and SIGTERM ([`signal`]).
//!
//! The run's folder holds `trajectory.csv`, `contacts.csv`, `vtk/`, `x_history.png`,
//! `snapshots.png`, `geometry.json`, the bulk files, `summary.json` and, with checkpoints,
//! `checkpoint.json`. Tables and frames are written as the run goes, in whole rows and whole
//! files; whole-run files (plots, summary) at the end, by temporary file and rename.

mod action;
mod actions;
pub mod checkpoint;
mod compare;
mod error;
mod folder;
pub mod guards;
mod recorder;
pub mod recorders;
mod registry;
pub mod signal;
mod stepper;
pub(crate) use stepper::step_count;

pub use action::Action;
pub use checkpoint::{
    Checkpoint, RunSettings, CHECKPOINT_FILE, CHECKPOINT_FORMAT, CHECKPOINT_VERSION,
};
pub use compare::{comparison_table, plot_x_history, write_comparison, x_series, LabelledRun};
pub use error::RunError;
pub use guards::{GuardSpec, GuardState};
pub use recorder::{Frame, Recorder, RodTable};
pub use registry::{actions, recorders, RunContext};

use crate::app::scene::Scene;
use crate::world::ContactModel;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// How to run a scene.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// The contact model.
    pub model: ContactModel,
    /// Where to write the run's files (`None`: nothing is written).
    pub out_dir: Option<PathBuf>,
    /// Show a progress bar on stderr.
    pub progress: bool,
    /// Draw the progress bar in this group (runs in parallel threads share one terminal).
    pub progress_group: Option<indicatif::MultiProgress>,
    /// Override the scene's duration (s).
    pub duration: Option<f64>,
    /// Short name for titles (default: the scene's name).
    pub label: Option<String>,
    /// Write a checkpoint every this many simulated seconds, and at the end (needs
    /// `out_dir` and the paper's contacts).
    pub checkpoint_every: Option<f64>,
    /// Delete an earlier run's files in `out_dir` instead of refusing the folder.
    pub force: bool,
    /// Override the step cap of the scene's `guards.max_steps`.
    pub max_steps: Option<f64>,
    /// Stop cleanly on SIGINT and SIGTERM (installs the handlers; for the command line).
    pub handle_signals: bool,
    /// Take at most this many steps (a quick check of a scene: the run ends there as if its
    /// duration were reached; the step cap is still judged on the whole duration).
    pub steps: Option<u64>,
}

impl Default for RunOptions {
    /// The paper's contacts, no files, no progress bar, the scene's duration and guards.
    fn default() -> Self {
        RunOptions {
            model: ContactModel::Paper,
            out_dir: None,
            progress: false,
            progress_group: None,
            duration: None,
            label: None,
            checkpoint_every: None,
            force: false,
            max_steps: None,
            handle_signals: false,
            steps: None,
        }
    }
}

/// How a run ended.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RunStatus {
    /// It reached its duration.
    #[default]
    Finished,
    /// A signal stopped it at a step boundary (see [`RunSummary::signal`]).
    Interrupted,
}

/// What `summary.json` holds.
#[derive(Clone, Debug, Default, Serialize)]
pub struct RunSummary {
    /// The scene's name.
    pub scene: String,
    /// The contact model.
    pub model: ContactModel,
    /// How the run ended.
    pub status: RunStatus,
    /// The signal that stopped it (`SIGINT`, `SIGTERM`), if one did.
    pub signal: Option<String>,
    /// Steps taken.
    pub steps: u64,
    /// The time step (s).
    pub time_step: f64,
    /// Simulated time (s).
    pub duration: f64,
    /// Wall-clock time of the stepping (s), whole-run files excluded, over every part of a
    /// resumed run.
    pub wall_time_s: f64,
    /// Wall-clock seconds per simulated second.
    pub wall_time_per_simulated_second: f64,
    /// Kinetic + gravitational + elastic energy at the start (J).
    pub energy_start: f64,
    /// The same at the end (J).
    pub energy_end: f64,
    /// Its largest value over the samples (J).
    pub energy_max: f64,
    /// Largest overlap seen in any contact over the run (m).
    pub largest_overlap: f64,
    /// The same as a fraction of the smaller radius of the two bodies.
    pub largest_overlap_fraction: f64,
    /// Largest rise of the energy above its lowest sampled value, as a fraction of the
    /// scene's energy scale (see [`guards`]); `None` (`null`) when the scene starts with no
    /// energy to scale by (a pour into an empty box).
    pub energy_growth: Option<f64>,
    /// Contact-steps per pattern (a contact active for n steps counts n); under rapier's
    /// contacts, manifolds with points, under `rapier`.
    pub contact_counts: BTreeMap<String, u64>,
    /// Final centre of every rod (m), in index order (`null` for a rod a sink removed).
    pub final_positions: Vec<[f64; 3]>,
    /// For every free rod present at the start, the first time it touches a fixed rod (s).
    pub time_to_reach_fixed: Vec<Option<f64>>,
    /// The last checkpoint written, if any.
    pub checkpoint: Option<PathBuf>,
    /// The guards' thresholds.
    pub guards: GuardSpec,
    /// Warnings: the scene's (fields shorter than the step, a very long run, a duration shorter
    /// than rapier's step), then those the outputs add as they close (a plot left out, a pour
    /// that fell short).
    pub warnings: Vec<String>,
    /// Warnings from the guards (printed on stderr when raised).
    pub guard_warnings: Vec<String>,
}

/// The result of a run: the summary and the sampled x histories.
#[derive(Clone, Debug, Default)]
pub struct RunResult {
    /// The summary.
    pub summary: RunSummary,
    /// Sample times (s).
    pub times: Vec<f64>,
    /// x of every rod present from the first sample, at the sample times (m), index order.
    pub x: Vec<Vec<f64>>,
    /// Whether each of those rods is fixed.
    pub fixed: Vec<bool>,
}

/// Runs a scene and, with `out_dir`, writes its files (see the module doc).
pub fn run_scene(scene: &Scene, options: &RunOptions) -> Result<RunResult, RunError> {
    stepper::Run::fresh(scene, options)?.run()
}

/// Checks what [`run_scene`] checks before its first step (the options, the scene's values,
/// the time step and step count, the run folder), writing nothing: for a caller that starts
/// several runs and wants them all refused before any of them runs.
pub fn check_run(scene: &Scene, options: &RunOptions) -> Result<(), RunError> {
    stepper::Run::check(scene, options)
}

/// Continues the run of the checkpoint at `path` in its folder, up to `duration` (s; `None`:
/// the duration the run was started with, or its `--steps`), with `options`' progress bar
/// and signal handling (its other fields are those of the checkpointed run).
pub fn resume_run(
    path: &Path,
    duration: Option<f64>,
    options: &RunOptions,
) -> Result<RunResult, RunError> {
    stepper::Run::resumed(path, duration, options)?.run()
}

/// The scene's name, or "scene".
pub fn scene_name(scene: &Scene) -> String {
    scene.name.clone().unwrap_or_else(|| "scene".to_string())
}
