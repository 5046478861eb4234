//! The bulk keys' files (`measure_*.csv/png`, `sink_*.csv/png`, `bulk_summary.json`,
//! `packing.csv`, see [`crate::app::bulk`]), written at the end from the samples the
//! measurements and sinks take after every step. The [`BulkRun`] is shared with the
//! [`super::super::actions::BulkActions`] that pour and empty the sinks; its state is saved
//! in checkpoints by that action.

use super::super::recorder::{Frame, Recorder};
use super::super::{RunError, RunResult};
use crate::app::bulk::BulkRun;
use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::rc::Rc;

/// The bulk run, shared by its action and its recorder.
pub type SharedBulk = Rc<RefCell<BulkRun>>;

/// The bulk files.
pub struct BulkFiles {
    bulk: SharedBulk,
    dir: Option<PathBuf>,
}

impl BulkFiles {
    /// The files of `bulk`.
    pub fn new(bulk: SharedBulk) -> Self {
        BulkFiles { bulk, dir: None }
    }
}

impl Recorder for BulkFiles {
    fn name(&self) -> &'static str {
        "bulk"
    }

    fn files(&self) -> Vec<PathBuf> {
        let bulk = self.bulk.borrow();
        if bulk.is_empty() {
            return Vec::new();
        }
        let mut files = Vec::new();
        for (name, _) in bulk.recorders() {
            files.push(format!("measure_{name}.csv").into());
            files.push(format!("measure_{name}.png").into());
        }
        for (name, _) in bulk.sinks() {
            files.push(format!("sink_{name}.csv").into());
            files.push(format!("sink_{name}.png").into());
        }
        files.push("bulk_summary.json".into());
        if bulk.write_packing {
            files.push("packing.csv".into());
        }
        files
    }

    fn interval(&self) -> u64 {
        u64::MAX
    }

    fn start(&mut self, dir: Option<&Path>, frame: &Frame) -> Result<(), RunError> {
        self.dir = dir.map(Path::to_path_buf);
        // the samples at t = 0
        self.bulk.borrow_mut().after_step(frame.world);
        Ok(())
    }

    fn resume(&mut self, dir: &Path, _state: &serde_json::Value) -> Result<(), RunError> {
        self.dir = Some(dir.to_path_buf());
        Ok(())
    }

    fn after_step(&mut self, frame: &Frame) -> Result<(), RunError> {
        self.bulk.borrow_mut().after_step(frame.world);
        Ok(())
    }

    fn sample(&mut self, _frame: &Frame) -> Result<(), RunError> {
        Ok(())
    }

    fn flush(&mut self) -> Result<serde_json::Value, RunError> {
        Ok(serde_json::Value::Null)
    }

    fn finish(&mut self, frame: &Frame, result: &mut RunResult) -> Result<(), RunError> {
        let bulk = self.bulk.borrow();
        // a pour that found no room for rods due by its last call (before the last step;
        // rods due during that step were never tried): said, not only counted in
        // bulk_summary.json
        let last_call = frame.time - frame.world.time_step();
        for (name, pour) in bulk.pours() {
            let (poured, due) = (pour.poured(), pour.due_by(last_call));
            if poured < due {
                result.summary.warnings.push(format!(
                    "{name}: {poured} of the {due} rods due by t = {last_call:.3e} s poured (of \
                     its {}); the others found no room in its region (a lower rate, a larger \
                     region or more time lets them in)",
                    pour.total()
                ));
            }
        }
        if let Some(dir) = &self.dir {
            bulk.finish(dir, frame.world)?;
        }
        Ok(())
    }
}
