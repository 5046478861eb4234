//! Calibration: fitting scene parameters (friction and restitution of chosen pairs, or any
//! value a JSON pointer reaches) within bounds so that simulated time histories of chosen rods
//! match a measured CSV, by least squares over ensembles run through the sweep engine
//! ([`crate::app::sweep`]); reporting the fitted values, their uncertainty and pictures.
//! `rapier-rods calibrate CALIBRATION.json --out DIR`; the file is documented in
//! `docs/sweeps.md`.
//!
//! [`file`](mod@file) (the calibration file), [`measured`] (the measurement CSV), [`evaluate`] (batches
//! of runs), [`fit`] (the ensemble Gauss-Newton fit and its covariance), [`linalg`] (small
//! dense solves), [`report`] and [`plots`] (what is written), [`synthetic`] (noisy synthetic
//! measurements for checking a calibration).

pub mod evaluate;
pub mod file;
pub mod fit;
pub mod linalg;
pub mod measured;
pub mod plots;
pub mod report;
pub mod synthetic;

use crate::app::sweep::SweepError;
use std::path::{Path, PathBuf};

/// What a calibration found and wrote.
#[derive(Clone, Debug)]
pub struct CalibrationOutcome {
    /// The checked calibration.
    pub calibration: file::Calibration,
    /// The fit.
    pub fit: fit::FitResult,
    /// Runs made (or found finished from an earlier run of the same calibration).
    pub runs: usize,
    /// Files written.
    pub written: Vec<PathBuf>,
}

/// Runs a calibration file into `out` with `jobs` runs at a time.
pub fn calibrate(
    path: &Path,
    out: &Path,
    jobs: usize,
    progress: bool,
) -> Result<CalibrationOutcome, SweepError> {
    let calibration = file::Calibration::load(path)?;
    let observations = measured::read(&calibration.measured)?;
    let mut ev = evaluate::Evaluator::new(&calibration, &observations, out, jobs, progress)?;
    let fit = fit::fit(&calibration, &mut ev, progress)?;
    let written = report::write(&calibration, &observations, &fit, &ev, out)?;
    Ok(CalibrationOutcome {
        runs: ev.history.len(),
        calibration: calibration.clone(),
        fit,
        written,
    })
}
