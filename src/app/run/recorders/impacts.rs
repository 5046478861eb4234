//! `impacts.csv`: every contact of the run from its first step to its last (the impact log,
//! fed after every step, never sampled), written at the end; see
//! [`crate::app::output::impact_table`].

use super::super::recorder::{Frame, Recorder};
use super::super::{RunError, RunResult};
use super::state_of;
use crate::app::output::write_impacts_csv;
use crate::impacts::ImpactLog;
use crate::world::ContactModel;
use std::path::{Path, PathBuf};

const CSV: &str = "impacts.csv";

/// The impact log and its table.
#[derive(Default)]
pub struct Impacts {
    dir: Option<PathBuf>,
    log: ImpactLog,
}

impl Impacts {
    /// An empty log.
    pub fn new() -> Self {
        Self::default()
    }
}

impl Recorder for Impacts {
    fn name(&self) -> &'static str {
        "impacts"
    }

    fn files(&self) -> Vec<PathBuf> {
        vec![CSV.into()]
    }

    fn interval(&self) -> u64 {
        u64::MAX
    }

    fn start(&mut self, dir: Option<&Path>, frame: &Frame) -> Result<(), RunError> {
        if frame.world.contact_model() == ContactModel::Paper {
            self.dir = dir.map(Path::to_path_buf);
        }
        Ok(())
    }

    fn resume(&mut self, dir: &Path, state: &serde_json::Value) -> Result<(), RunError> {
        if !state.is_null() {
            self.log = state_of(state, "log", &dir.join(CSV))?;
            self.dir = Some(dir.to_path_buf());
        }
        Ok(())
    }

    fn after_step(&mut self, frame: &Frame) -> Result<(), RunError> {
        if self.dir.is_some() {
            let w = frame.world;
            self.log
                .record(w.contact_time(), w.time_step(), w.contacts());
        }
        Ok(())
    }

    fn sample(&mut self, _frame: &Frame) -> Result<(), RunError> {
        Ok(())
    }

    fn flush(&mut self) -> Result<serde_json::Value, RunError> {
        if self.dir.is_none() {
            return Ok(serde_json::Value::Null);
        }
        serde_json::to_value(&self.log)
            .map(|log| serde_json::json!({ "log": log }))
            .map_err(|e| RunError::Checkpoint {
                path: PathBuf::from(CSV),
                message: e.to_string(),
            })
    }

    fn finish(&mut self, _frame: &Frame, _result: &mut RunResult) -> Result<(), RunError> {
        if let Some(dir) = &self.dir {
            write_impacts_csv(&dir.join(CSV), self.log.clone())?;
        }
        Ok(())
    }
}
