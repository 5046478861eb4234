//! What stops a run.

use crate::app::output::OutputError;
use crate::app::scene::SceneError;
use crate::world::SnapshotError;
use std::path::PathBuf;

/// An error of a run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scene is invalid.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// An output file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The output folder cannot be used.
    #[error("--out {}: {message}", .path.display())]
    Folder {
        /// The folder.
        path: PathBuf,
        /// Why not.
        message: String,
    },
    /// An option of the run is out of range.
    #[error("{option} = {value}: {reason}")]
    Option {
        /// The option (`--checkpoint-every`).
        option: &'static str,
        /// Its value.
        value: String,
        /// What it must be.
        reason: String,
    },
    /// The run would take more steps than allowed.
    #[error(
        "the run needs {steps:.3e} steps ({} s at a step of {time_step:e} s), more than \
         the cap of {cap:.3e}: shorten the duration, or raise the cap with --max-steps N (or \
         \"guards\": {{\"max_steps\": N}} in the scene)",
        crate::app::output::fmt_num(*.duration)
    )]
    TooManySteps {
        /// Steps the run needs.
        steps: f64,
        /// The duration (s).
        duration: f64,
        /// The step (s).
        time_step: f64,
        /// The cap.
        cap: f64,
    },
    /// A rod's state became non-finite (NaN or infinite), or rapier had to disable it.
    #[error(
        "the simulation diverged at step {step}, t = {time} s: rod {rod}'s {what} is no longer \
         finite{}",
        checkpoint_note(.checkpoint)
    )]
    Diverged {
        /// Steps taken.
        step: u64,
        /// Simulated time (s).
        time: f64,
        /// The rod.
        rod: usize,
        /// Which of its values.
        what: String,
        /// The checkpoint of the last good state, if one was written.
        checkpoint: Option<PathBuf>,
    },
    /// Two bodies overlap by more than the error fraction of the smaller radius.
    #[error(
        "the simulation blew up at step {step}, t = {time} s: {bodies} overlap by {overlap:.3e} \
         m, {percent:.1}% of the radius (limit {limit_percent}%): the contact is too soft or the \
         step too long for the speeds reached{}",
        checkpoint_note(.checkpoint)
    )]
    Overlap {
        /// Steps taken.
        step: u64,
        /// Simulated time (s).
        time: f64,
        /// The two bodies, e.g. `rod 2 and wall 0`.
        bodies: String,
        /// The overlap (m).
        overlap: f64,
        /// The overlap in percent of the radius.
        percent: f64,
        /// The limit (percent).
        limit_percent: f64,
        /// The checkpoint of the last good state, if one was written.
        checkpoint: Option<PathBuf>,
    },
    /// A rod moves further in one step than a contact may overlap: contacts cannot resolve
    /// it (it would pass through a wall or a rod).
    #[error(
        "the simulation blew up at step {step}, t = {time} s: rod {rod} moves {distance:.3e} m \
         in one step, {percent:.3e}% of its radius (limit {limit_percent}%, guards.overlap_error): \
         the step is too long for the speeds reached, or a force (gravity, a moving wall) is \
         beyond what the contacts can hold{}",
        checkpoint_note(.checkpoint)
    )]
    TooFast {
        /// Steps taken.
        step: u64,
        /// Simulated time (s).
        time: f64,
        /// The rod.
        rod: usize,
        /// How far a point of it moves in one step (m).
        distance: f64,
        /// That in percent of its radius.
        percent: f64,
        /// The limit (percent).
        limit_percent: f64,
        /// The checkpoint of the last good state, if one was written.
        checkpoint: Option<PathBuf>,
    },
    /// A checkpoint could not be read or does not fit.
    #[error("checkpoint {}: {message}", .path.display())]
    Checkpoint {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A world snapshot was refused.
    #[error(transparent)]
    Snapshot(#[from] SnapshotError),
}

fn checkpoint_note(checkpoint: &Option<PathBuf>) -> String {
    match checkpoint {
        Some(p) => format!("; the last good state is in {}", p.display()),
        None => String::new(),
    }
}
