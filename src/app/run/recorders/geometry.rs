//! `geometry.json`: the rods' shapes and the walls in world coordinates, for the viewer
//! (`rapier-rods view`), written at the end; with the stretches of samples that had no rod
//! (before a pour, after a sink emptied the run): no sample writes a trajectory row without a
//! rod, so the viewer learns them here.

use super::super::recorder::{Frame, Recorder};
use super::super::{RunError, RunResult};
use super::state_of;
use crate::app::viewer::write_geometry_json;
use std::path::{Path, PathBuf};

const FILE: &str = "geometry.json";

/// What a checkpoint keeps of [`Geometry`]: the stretches without a rod so far.
#[derive(Debug, Default, serde::Serialize, serde::Deserialize)]
struct EmptyState {
    empty: Vec<[f64; 2]>,
    was_empty: bool,
}

/// The viewer's geometry.
pub struct Geometry {
    /// The trajectory's sample interval (steps): this recorder looks at the same samples.
    every: u64,
    dir: Option<PathBuf>,
    /// The stretches of samples without a rod so far: the first and last sample time of each
    /// (s).
    empty: Vec<[f64; 2]>,
    /// Whether the last sample had no rod (its stretch is still open).
    was_empty: bool,
}

impl Geometry {
    /// Written at the end; looks at the trajectory's samples, every `every` steps, for those
    /// without a rod.
    pub fn new(every: u64) -> Self {
        Geometry {
            every,
            dir: None,
            empty: Vec::new(),
            was_empty: false,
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
    /// at its end.
    fn at_end(&self) -> bool {
        true
    }

    fn start(&mut self, dir: Option<&Path>, _frame: &Frame) -> Result<(), RunError> {
        self.dir = dir.map(Path::to_path_buf);
        Ok(())
    }

    fn resume(&mut self, dir: &Path, state: &serde_json::Value) -> Result<(), RunError> {
        self.dir = Some(dir.to_path_buf());
        // the stretches before the checkpoint, and whether it was taken in one (a checkpoint
        // from before they were kept has none)
        if !state.is_null() {
            let path = dir.join(FILE);
            self.empty = state_of(state, "empty", &path)?;
            self.was_empty = state_of(state, "was_empty", &path)?;
        }
        Ok(())
    }

    fn sample(&mut self, frame: &Frame) -> Result<(), RunError> {
        let empty = !frame.rods.present.contains(&true);
        match self.empty.last_mut() {
            Some(stretch) if empty && self.was_empty => stretch[1] = frame.time,
            _ if empty => self.empty.push([frame.time; 2]),
            _ => {}
        }
        self.was_empty = empty;
        Ok(())
    }

    fn flush(&mut self) -> Result<serde_json::Value, RunError> {
        let state = EmptyState {
            empty: self.empty.clone(),
            was_empty: self.was_empty,
        };
        Ok(serde_json::to_value(state).expect("finite times serialise"))
    }

    fn finish(&mut self, frame: &Frame, _result: &mut RunResult) -> Result<(), RunError> {
        self.write(frame)
    }

    /// The shapes, so that the run's samples up to the error can be replayed (the viewer's
    /// way to see what went wrong); the walls as they stood when it stopped.
    fn on_failure(&mut self, frame: &Frame) -> Result<(), RunError> {
        self.write(frame)
    }
}

impl Geometry {
    fn write(&self, frame: &Frame) -> Result<(), RunError> {
        if let Some(dir) = &self.dir {
            // a run that never had a rod has nothing to show, stretch or not
            let empty = if frame.rods.present.is_empty() {
                &[][..]
            } else {
                &self.empty[..]
            };
            write_geometry_json(&dir.join(FILE), frame.world, empty)?;
        }
        Ok(())
    }
}
