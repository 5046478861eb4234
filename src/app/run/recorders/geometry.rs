//! `geometry.json`: the rods' shapes and the walls in world coordinates, for the viewer
//! (`rapier-rods view`), written at the end.

use super::super::recorder::{Frame, Recorder};
use super::super::{RunError, RunResult};
use crate::app::viewer::write_geometry_json;
use std::path::{Path, PathBuf};

const FILE: &str = "geometry.json";

/// The viewer's geometry.
#[derive(Default)]
pub struct Geometry {
    dir: Option<PathBuf>,
}

impl Geometry {
    /// Written at the end.
    pub fn new() -> Self {
        Self::default()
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
        u64::MAX
    }

    fn start(&mut self, dir: Option<&Path>, _frame: &Frame) -> Result<(), RunError> {
        self.dir = dir.map(Path::to_path_buf);
        Ok(())
    }

    fn resume(&mut self, dir: &Path, _state: &serde_json::Value) -> Result<(), RunError> {
        self.dir = Some(dir.to_path_buf());
        Ok(())
    }

    fn sample(&mut self, _frame: &Frame) -> Result<(), RunError> {
        Ok(())
    }

    fn flush(&mut self) -> Result<serde_json::Value, RunError> {
        Ok(serde_json::Value::Null)
    }

    fn finish(&mut self, frame: &Frame, _result: &mut RunResult) -> Result<(), RunError> {
        if let Some(dir) = &self.dir {
            write_geometry_json(&dir.join(FILE), frame.world)?;
        }
        Ok(())
    }
}
