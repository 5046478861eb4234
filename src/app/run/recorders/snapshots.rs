//! `snapshots.png`: the rods seen from above at five moments of the run and at its end.

use super::super::recorder::{Frame, Recorder};
use super::super::{RunError, RunResult};
use super::state_of;
use crate::app::output::{plot_snapshots, RodOutline};
use rapier3d_f64::math::Vector;
use std::path::{Path, PathBuf};

const PLOT: &str = "snapshots.png";

/// A rod seen from above: centre, in-plane axis, half length, radius, fixed.
type Outline = ([f64; 2], [f64; 2], f64, f64, bool);

/// The snapshots plot.
pub struct Snapshots {
    every: u64,
    title: String,
    /// The plot's extent (m): the chute's, or (`None`) the rods'.
    extent: Option<((f64, f64), (f64, f64))>,
    dir: Option<PathBuf>,
    /// Time (s) and centre, in-plane axis, half length, radius, fixed of every rod.
    shots: Vec<(f64, Vec<Outline>)>,
}

impl Snapshots {
    /// A snapshot every `every` steps; `extent` as for [`plot_snapshots`] (`None`: the
    /// rods' own).
    pub fn new(every: u64, title: String, extent: Option<((f64, f64), (f64, f64))>) -> Self {
        Snapshots {
            every,
            title,
            extent,
            dir: None,
            shots: Vec::new(),
        }
    }

    fn outlines(&self) -> Vec<(f64, Vec<RodOutline>)> {
        self.shots
            .iter()
            .map(|(t, rods)| {
                let outlines = rods
                    .iter()
                    .map(|&(center, axis, half_length, radius, fixed)| RodOutline {
                        center,
                        axis,
                        half_length,
                        radius,
                        fixed,
                    })
                    .collect();
                (*t, outlines)
            })
            .collect()
    }
}

fn extent(snapshots: &[(f64, Vec<RodOutline>)]) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (_, rods) in snapshots {
        for r in rods {
            let reach = r.half_length + r.radius;
            x0 = x0.min(r.center[0] - reach);
            x1 = x1.max(r.center[0] + reach);
            y0 = y0.min(r.center[1] - reach);
            y1 = y1.max(r.center[1] + reach);
        }
    }
    ((x0, x1), (y0, y1))
}

impl Recorder for Snapshots {
    fn name(&self) -> &'static str {
        "snapshots"
    }

    fn files(&self) -> Vec<PathBuf> {
        vec![PLOT.into()]
    }

    fn interval(&self) -> u64 {
        self.every
    }

    fn at_end(&self) -> bool {
        true
    }

    fn start(&mut self, dir: Option<&Path>, _frame: &Frame) -> Result<(), RunError> {
        self.dir = dir.map(Path::to_path_buf);
        Ok(())
    }

    fn resume(&mut self, dir: &Path, state: &serde_json::Value) -> Result<(), RunError> {
        self.shots = state_of(state, "shots", &dir.join(PLOT))?;
        self.dir = Some(dir.to_path_buf());
        Ok(())
    }

    fn sample(&mut self, frame: &Frame) -> Result<(), RunError> {
        if self.dir.is_none() || self.shots.last().is_some_and(|(t, _)| *t == frame.time) {
            return Ok(());
        }
        let rods = frame
            .world
            .dem
            .rods()
            .enumerate()
            .filter(|(i, _)| frame.rods.present[*i])
            .map(|(i, (h, shape, _))| {
                let rb = frame.world.rod_body(h);
                let (c, a) = (rb.translation(), *rb.rotation() * Vector::Z);
                let fixed = frame.rods.fixed[i];
                (
                    [c.x, c.y],
                    [a.x, a.y],
                    0.5 * shape.length,
                    shape.radius,
                    fixed,
                )
            })
            .collect();
        self.shots.push((frame.time, rods));
        Ok(())
    }

    fn flush(&mut self) -> Result<serde_json::Value, RunError> {
        Ok(serde_json::json!({ "shots": self.shots }))
    }

    fn finish(&mut self, _frame: &Frame, _result: &mut RunResult) -> Result<(), RunError> {
        let Some(dir) = &self.dir else {
            return Ok(());
        };
        let shots = self.outlines();
        if shots.iter().all(|(_, rods)| rods.is_empty()) {
            return Ok(());
        }
        let (xr, yr) = self.extent.unwrap_or_else(|| extent(&shots));
        plot_snapshots(&dir.join(PLOT), &self.title, xr, yr, &shots)?;
        Ok(())
    }
}
