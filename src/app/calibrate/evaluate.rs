//! Evaluating parameter points through the sweep engine: each batch of points is a sweep with
//! a list design (one variant per point) in `OUT/evaluations/batch_NN`, run locally in
//! subprocesses, and each run's trajectory is compared with the measurement. The fit is
//! deterministic, so a rerun of the same calibration finds its batches finished and skips
//! them.

use super::file::Calibration;
use super::measured::Observation;
use crate::app::scene::Scene;
use crate::app::sweep::file::{read_base, BaseScene, Design, Factor, FactorKind, SweepDef, Target};
use crate::app::sweep::folder::{self, State};
use crate::app::sweep::metrics::{interpolate, Trajectory, TrajectoryColumns};
use crate::app::sweep::plan::Plan;
use crate::app::sweep::pointer::Pointer;
use crate::app::sweep::runner::{self, LocalOptions};
use crate::app::sweep::SweepError;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// One evaluated point.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// The parameters.
    pub theta: Vec<f64>,
    /// Simulated minus measured, one per observation (`None`: the run failed).
    pub residuals: Option<Vec<f64>>,
    /// Sum of squared residuals (m²; infinite when the run failed).
    pub sse: f64,
    /// Why the run failed.
    pub error: Option<String>,
    /// Its folder (`evaluations/batch_NN/variants/vXXXX`).
    pub folder: PathBuf,
}

/// Runs batches of points.
pub struct Evaluator<'a> {
    calibration: &'a Calibration,
    observations: &'a [Observation],
    base: BaseScene,
    out: PathBuf,
    jobs: usize,
    progress: bool,
    batches: usize,
    /// Every evaluation so far, in order.
    pub history: Vec<Evaluation>,
}

impl<'a> Evaluator<'a> {
    /// An evaluator writing under `out`. Checks the measurement against the base scene (with
    /// the calibration's `set` and the parameters at both ends of their bounds): the rods
    /// exist, the times are within the run.
    pub fn new(
        calibration: &'a Calibration,
        observations: &'a [Observation],
        out: &Path,
        jobs: usize,
        progress: bool,
    ) -> Result<Self, SweepError> {
        let dir = calibration.base.parent().unwrap_or(Path::new("."));
        let file = calibration
            .base
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default();
        let base = read_base("base", dir, &file, "base".to_string())?;
        let ev = Evaluator {
            calibration,
            observations,
            base,
            out: out.to_path_buf(),
            jobs,
            progress,
            batches: 0,
            history: Vec::new(),
        };
        let ends: Vec<Vec<f64>> = [0.0, 1.0]
            .iter()
            .map(|&u| calibration.parameters.iter().map(|p| p.at(u)).collect())
            .collect();
        let plan = ev.plan(&ends)?;
        let scene: Scene = serde_json::from_value(plan.variants[0].scene.clone()).map_err(|e| {
            SweepError::Folder {
                path: calibration.base.clone(),
                message: e.to_string(),
            }
        })?;
        let time_step = scene
            .build()
            .map_err(|e| SweepError::Folder {
                path: calibration.base.clone(),
                message: e.to_string(),
            })?
            .time_step;
        let bad = |message: String| SweepError::File {
            path: calibration.measured.clone(),
            message,
        };
        for o in observations {
            if o.rod >= scene.rods.len() {
                return Err(bad(format!(
                    "rod {} is not in the scene ({} rods)",
                    o.rod,
                    scene.rods.len()
                )));
            }
            // The run takes whole steps up to at least its duration.
            if o.time > scene.duration + time_step {
                return Err(bad(format!(
                    "time {} s is after the end of the run (duration {} s, last step at most \
                     {} s)",
                    o.time,
                    scene.duration,
                    scene.duration + time_step
                )));
            }
        }
        Ok(ev)
    }

    /// The sweep of a batch: one variant per point, in order.
    fn plan(&self, points: &[Vec<f64>]) -> Result<Plan, SweepError> {
        let c = self.calibration;
        let set = (c.set.iter().enumerate())
            .map(|(i, s)| {
                let field = format!("set[{i}].pointer");
                let pointer = Pointer::parse(&s.pointer).map_err(|m| SweepError::Field {
                    field: field.clone(),
                    message: format!("= \"{}\": {m}", s.pointer),
                })?;
                Ok((Target { field, pointer }, s.value.clone()))
            })
            .collect::<Result<Vec<_>, SweepError>>()?;
        let factors = (c.parameters.iter().enumerate())
            .map(|(i, p)| Factor {
                field: p.field.clone(),
                name: p.name.clone(),
                targets: vec![Target {
                    field: format!("{}.pointer", p.field),
                    pointer: p.pointer.clone(),
                }],
                kind: FactorKind::Values(points.iter().map(|t| Value::from(t[i])).collect()),
            })
            .collect();
        Plan::expand(SweepDef {
            path: c.path.clone(),
            law: c.law,
            bases: vec![self.base.clone()],
            set,
            factors,
            design: Design::List,
            repetitions: None,
            metrics: Vec::new(),
            trajectory: TrajectoryColumns {
                time: c.trajectory.time.clone(),
                rod: c.trajectory.rod.clone(),
            },
        })
    }

    /// Residuals of a finished run.
    fn residuals(&self, run: &Path) -> Result<Vec<f64>, String> {
        let t = &self.calibration.trajectory;
        let columns = [t.x.clone(), t.y.clone(), t.z.clone()];
        let used: Vec<String> = (0..3)
            .filter(|a| self.observations.iter().any(|o| o.axis == *a))
            .map(|a| columns[a].clone())
            .collect();
        let names = TrajectoryColumns {
            time: t.time.clone(),
            rod: t.rod.clone(),
        };
        let trajectory = Trajectory::read(&run.join("trajectory.csv"), &names, &used)?;
        self.observations
            .iter()
            .map(|o| {
                let (times, values) = trajectory.series(o.rod, &columns[o.axis])?;
                Ok(interpolate(times, values, o.time)? - o.value)
            })
            .collect()
    }

    /// Runs a batch of points (parameter values, not fractions) and returns their
    /// evaluations, also appended to [`Evaluator::history`].
    pub fn evaluate(&mut self, points: &[Vec<f64>]) -> Result<Vec<Evaluation>, SweepError> {
        let dir = self
            .out
            .join("evaluations")
            .join(format!("batch_{:02}", self.batches));
        self.batches += 1;
        let plan = self.plan(points)?;
        let to_run = folder::prepare(&plan, &dir, true)?;
        if self.progress && !to_run.is_empty() {
            eprintln!(
                "batch {}: {} runs ({} finished earlier)",
                self.batches - 1,
                to_run.len(),
                points.len() - to_run.len()
            );
        }
        runner::run_local(
            &dir,
            &to_run,
            LocalOptions {
                jobs: self.jobs,
                progress: false,
            },
        )?;
        let mut out = Vec::new();
        for (v, theta) in plan.variants.iter().zip(points) {
            let vdir = folder::variant_dir(&dir, &v.id);
            let (residuals, error) = match folder::state(&vdir) {
                State::Done(_) => match self.residuals(&vdir.join(folder::RUN)) {
                    Ok(r) => (Some(r), None),
                    Err(e) => (None, Some(e)),
                },
                State::Failed(s) => (None, s.error),
                State::Pending => (None, Some("did not run".to_string())),
            };
            let sse = residuals
                .as_ref()
                .map_or(f64::INFINITY, |r| r.iter().map(|x| x * x).sum());
            out.push(Evaluation {
                theta: theta.clone(),
                residuals,
                sse,
                error,
                folder: vdir,
            });
        }
        self.history.extend(out.iter().cloned());
        Ok(out)
    }
}
