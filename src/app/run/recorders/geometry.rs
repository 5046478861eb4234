//! `geometry.json`: the rods' shapes and the walls in world coordinates, for the viewer
//! (`rapier-rods view`), written at the end; with, for a run that a sink empties, the time of
//! its first sample without a rod (no sample writes a trajectory row without a rod, so the
//! viewer learns it here).

use super::super::recorder::{Frame, Recorder};
use super::super::{RunError, RunResult};
use crate::app::viewer::write_geometry_json;
use std::path::{Path, PathBuf};

const FILE: &str = "geometry.json";

/// The viewer's geometry.
pub struct Geometry {
    /// The trajectory's sample interval (steps): this recorder looks at the same samples.
    every: u64,
    dir: Option<PathBuf>,
    /// The time (s) of the first sample of the current stretch without a rod, `None` while
    /// a rod is present.
    empty_since: Option<f64>,
}

impl Geometry {
    /// Written at the end; looks at the trajectory's samples, every `every` steps, for the
    /// first one without a rod.
    pub fn new(every: u64) -> Self {
        Geometry {
            every,
            dir: None,
            empty_since: None,
        }
    }
}

impl Recorder for Geometry {
    fn name(&self) -> &'static str {
        "geometry"
    }

    fn files(&self) -> Vec<PathBuf> {
        vec![FILE.into()]
    }

    fn interval(&self) -> u64 {
        self.every
    }

    /// As the trajectory: a run that empties between its last sample and its end is empty
    /// at the end.
    fn at_end(&self) -> bool {
        true
    }

    fn start(&mut self, dir: Option<&Path>, _frame: &Frame) -> Result<(), RunError> {
        self.dir = dir.map(Path::to_path_buf);
        Ok(())
    }

    fn resume(&mut self, dir: &Path, state: &serde_json::Value) -> Result<(), RunError> {
        self.dir = Some(dir.to_path_buf());
        // a checkpoint taken while the run was empty carries when that began
        self.empty_since = state.get("empty_since").and_then(serde_json::Value::as_f64);
        Ok(())
    }

    fn sample(&mut self, frame: &Frame) -> Result<(), RunError> {
        if frame.rods.present.iter().any(|&p| p) {
            self.empty_since = None;
        } else if self.empty_since.is_none() {
            self.empty_since = Some(frame.time);
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<serde_json::Value, RunError> {
        Ok(match self.empty_since {
            Some(t) => serde_json::json!({ "empty_since": t }),
            None => serde_json::Value::Null,
        })
    }

    fn finish(&mut self, frame: &Frame, _result: &mut RunResult) -> Result<(), RunError> {
        if let Some(dir) = &self.dir {
            // emptied: there were rods, and none is left
            let emptied = !frame.rods.present.is_empty() && !frame.rods.present.contains(&true);
            let emptied_at = self.empty_since.filter(|_| emptied);
            write_geometry_json(&dir.join(FILE), frame.world, emptied_at)?;
        }
        Ok(())
    }
}
