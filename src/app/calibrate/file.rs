//! The calibration file: a base scene, values set in it, the measured CSV, the parameters to
//! fit (a JSON pointer and bounds each) and the fit's settings. Documented in
//! `docs/sweeps.md`; every error names the field and value.

use crate::app::sweep::file::{positive_count, read_json, seed, Law, SetSpec};
use crate::app::sweep::pointer::Pointer;
use crate::app::sweep::SweepError;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The calibration file as written.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct CalibrationFile {
    /// The base scene, relative to this file.
    pub base: String,
    /// The contact law.
    #[serde(default)]
    pub law: Law,
    /// Values set in every run before the parameters.
    #[serde(default)]
    pub set: Vec<SetSpec>,
    /// The measured CSV (columns `time`, `rod`, `x` and optionally `y`, `z`), relative to
    /// this file.
    pub measured: String,
    /// The parameters to fit.
    pub parameters: Vec<ParameterSpec>,
    /// Settings of the fit.
    #[serde(default)]
    pub fit: FitSpec,
    /// Names of the simulated trajectory's columns.
    #[serde(default)]
    pub trajectory: CalTrajectoryColumns,
}

/// A parameter as written.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct ParameterSpec {
    /// Its name in the report.
    pub name: String,
    /// Where it goes in the scene (a JSON pointer, `*` allowed).
    pub pointer: String,
    /// `[low, high]`.
    pub bounds: Vec<f64>,
}

/// Settings of the fit as written (all optional).
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct FitSpec {
    /// Points of the initial Latin hypercube over the bounds.
    #[serde(default = "default_initial_points")]
    pub initial_points: i64,
    /// Its seed.
    #[serde(default = "default_seed")]
    pub seed: i64,
    /// Most Gauss-Newton iterations after the initial design.
    #[serde(default = "default_max_iterations")]
    pub max_iterations: i64,
    /// Half-width of the finite differences, as a fraction of each parameter's range.
    #[serde(default = "default_step")]
    pub step: f64,
    /// The fit stops when a Gauss-Newton step moves every parameter by less than this
    /// fraction of its range.
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
}

fn default_initial_points() -> i64 {
    8
}
fn default_seed() -> i64 {
    1
}
fn default_max_iterations() -> i64 {
    12
}
fn default_step() -> f64 {
    0.01
}
fn default_tolerance() -> f64 {
    1e-3
}

impl Default for FitSpec {
    fn default() -> Self {
        FitSpec {
            initial_points: default_initial_points(),
            seed: default_seed(),
            max_iterations: default_max_iterations(),
            step: default_step(),
            tolerance: default_tolerance(),
        }
    }
}

/// Column names of the simulated trajectory.
#[derive(Deserialize, Debug, Clone, PartialEq, Eq)]
#[serde(deny_unknown_fields)]
pub struct CalTrajectoryColumns {
    /// Time; default `time_s`.
    #[serde(default = "col_time")]
    pub time: String,
    /// Rod index; default `rod`.
    #[serde(default = "col_rod")]
    pub rod: String,
    /// x; default `x_m`.
    #[serde(default = "col_x")]
    pub x: String,
    /// y; default `y_m`.
    #[serde(default = "col_y")]
    pub y: String,
    /// z; default `z_m`.
    #[serde(default = "col_z")]
    pub z: String,
}

fn col_time() -> String {
    "time_s".into()
}
fn col_rod() -> String {
    "rod".into()
}
fn col_x() -> String {
    "x_m".into()
}
fn col_y() -> String {
    "y_m".into()
}
fn col_z() -> String {
    "z_m".into()
}

impl Default for CalTrajectoryColumns {
    fn default() -> Self {
        CalTrajectoryColumns {
            time: col_time(),
            rod: col_rod(),
            x: col_x(),
            y: col_y(),
            z: col_z(),
        }
    }
}

/// A checked parameter.
#[derive(Clone, Debug)]
pub struct Parameter {
    /// Name.
    pub name: String,
    /// `parameters[i]`.
    pub field: String,
    /// Where it goes.
    pub pointer: Pointer,
    /// Lower bound.
    pub low: f64,
    /// Upper bound.
    pub high: f64,
}

impl Parameter {
    /// The value at `u` in [0, 1] of the range.
    pub fn at(&self, u: f64) -> f64 {
        self.low + u * (self.high - self.low)
    }

    /// The range, high - low.
    pub fn range(&self) -> f64 {
        self.high - self.low
    }
}

/// Checked settings of the fit.
#[derive(Clone, Copy, Debug)]
pub struct FitSettings {
    /// Points of the initial design.
    pub initial_points: usize,
    /// Its seed.
    pub seed: u64,
    /// Most iterations.
    pub max_iterations: usize,
    /// Finite-difference half-width (fraction of the range).
    pub step: f64,
    /// Convergence tolerance (fraction of the range).
    pub tolerance: f64,
}

/// A checked calibration.
#[derive(Clone, Debug)]
pub struct Calibration {
    /// The calibration file.
    pub path: PathBuf,
    /// The base scene file.
    pub base: PathBuf,
    /// The law.
    pub law: Law,
    /// Values set before the parameters.
    pub set: Vec<SetSpec>,
    /// The measured CSV file.
    pub measured: PathBuf,
    /// The parameters.
    pub parameters: Vec<Parameter>,
    /// The fit's settings.
    pub fit: FitSettings,
    /// Trajectory columns.
    pub trajectory: CalTrajectoryColumns,
}

fn invalid(field: impl Into<String>, message: impl Into<String>) -> SweepError {
    SweepError::Field {
        field: field.into(),
        message: message.into(),
    }
}

impl Calibration {
    /// Reads and checks a calibration file.
    pub fn load(path: &Path) -> Result<Calibration, SweepError> {
        let file: CalibrationFile = read_json(path)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        if file.parameters.is_empty() {
            return Err(invalid(
                "parameters",
                "= []: give at least one parameter to fit",
            ));
        }
        let mut parameters = Vec::new();
        for (i, p) in file.parameters.iter().enumerate() {
            let field = format!("parameters[{i}]");
            if p.name.is_empty() || parameters.iter().any(|q: &Parameter| q.name == p.name) {
                return Err(invalid(
                    format!("{field}.name"),
                    format!("= \"{}\": names must be non-empty and distinct", p.name),
                ));
            }
            let pointer = Pointer::parse(&p.pointer).map_err(|m| {
                invalid(
                    format!("{field}.pointer"),
                    format!("= \"{}\": {m}", p.pointer),
                )
            })?;
            let [low, high] = p.bounds.as_slice() else {
                return Err(invalid(
                    format!("{field}.bounds"),
                    format!("= {:?}: give [low, high]", p.bounds),
                ));
            };
            if !(low.is_finite() && high.is_finite() && low < high) {
                return Err(invalid(
                    format!("{field}.bounds"),
                    format!("= [{low}, {high}]: need low < high"),
                ));
            }
            parameters.push(Parameter {
                name: p.name.clone(),
                field,
                pointer,
                low: *low,
                high: *high,
            });
        }
        let f = &file.fit;
        let initial_points = positive_count("fit.initial_points", f.initial_points, "points")?;
        let max_iterations = positive_count("fit.max_iterations", f.max_iterations, "iterations")?;
        for (field, v, hi) in [
            ("fit.step", f.step, 0.25),
            ("fit.tolerance", f.tolerance, 0.5),
        ] {
            if !(v > 0.0 && v <= hi) {
                return Err(invalid(
                    field,
                    format!("= {v}: a fraction of the parameter ranges in (0, {hi}]"),
                ));
            }
        }
        Ok(Calibration {
            path: path.to_path_buf(),
            base: dir.join(&file.base),
            law: file.law,
            set: file.set,
            measured: dir.join(&file.measured),
            parameters,
            fit: FitSettings {
                initial_points,
                seed: seed("fit.seed", f.seed)?,
                max_iterations,
                step: f.step,
                tolerance: f.tolerance,
            },
            trajectory: file.trajectory,
        })
    }
}
