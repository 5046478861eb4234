//! The per-step actions of a bulk scene ([`BulkRun`]): pouring, sinks, measurements, and the
//! files they leave in the run's folder. The stepping loop calls
//!
//! ```text
//! bulk.after_step(&world);            // once before the first step: samples at t = 0
//! loop {
//!     bulk.before_step(&mut world)?;  // pours the rods due, sinks remove what entered
//!     world.step();
//!     bulk.after_step(&world);        // measurements and sink totals due at the new time
//! }
//! bulk.finish(dir, &world)?;          // CSVs, plots, bulk_summary.json, packing.csv
//! ```
//!
//! Moving walls are not here: their schedules live in the world ([`RodWorld::step`] sets
//! their velocities).
//!
//! Files, for a measurement named `core` and a sink named `outlet`:
//! `measure_core.csv` (the [`crate::app::measure::COLUMNS`]), `measure_core.png` (volume
//! fraction, coordination, S2 and the mean angle, kinetic energy against time),
//! `sink_outlet.csv` (`time_s, count, mass_kg, mass_rate_kg_s`), `sink_outlet.png` (removed
//! mass and the mass flow rate against time), `bulk_summary.json` (what each pour placed, each
//! sink's totals and mean flow rate, each measurement's last sample and the means of its
//! second half), and `packing.csv` with `packing.write`.

mod files;

use crate::app::insert::{InsertError, Pourer};
use crate::app::measure::Recorder;
use crate::app::output::OutputError;
use crate::app::sink::Sink;
use crate::error::DemError;
use crate::world::RodWorld;
use std::path::{Path, PathBuf};

pub use files::{BulkSummary, MeasureSummary, PourSummary, SinkSummary};

/// The state of a [`BulkRun`] in a checkpoint: rods poured by each pour, each sink's totals
/// and samples, each measurement's samples.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BulkState {
    /// Rods inserted by each pour.
    pub poured: Vec<u64>,
    /// Each sink's state.
    pub sinks: Vec<crate::app::sink::SinkState>,
    /// Each measurement's state.
    pub measurements: Vec<crate::app::measure::MeasureState>,
}

/// Pours, sinks and measurements of a run (see the module doc).
#[derive(Clone, Debug, Default)]
pub struct BulkRun {
    pours: Vec<(String, Pourer)>,
    sinks: Vec<(String, Sink)>,
    recorders: Vec<(String, Recorder)>,
    /// Write `packing.csv` at the end.
    pub write_packing: bool,
}

impl BulkRun {
    /// Adds a pour named `name` (in errors: `pour[0]`).
    pub fn add_pour(&mut self, name: String, pourer: Pourer) {
        self.pours.push((name, pourer));
    }

    /// Adds a sink; its files are `sink_<name>.*`.
    pub fn add_sink(&mut self, name: String, sink: Sink) {
        self.sinks.push((name, sink));
    }

    /// Adds a measurement; its files are `measure_<name>.*`.
    pub fn add_recorder(&mut self, name: String, recorder: Recorder) {
        self.recorders.push((name, recorder));
    }

    /// Whether there is nothing to do (no pour, sink, measurement or packing to write).
    pub fn is_empty(&self) -> bool {
        self.pours.is_empty()
            && self.sinks.is_empty()
            && self.recorders.is_empty()
            && !self.write_packing
    }

    /// The pours.
    pub fn pours(&self) -> &[(String, Pourer)] {
        &self.pours
    }

    /// The sinks.
    pub fn sinks(&self) -> &[(String, Sink)] {
        &self.sinks
    }

    /// The measurements.
    pub fn recorders(&self) -> &[(String, Recorder)] {
        &self.recorders
    }

    /// Before a step at the world's time: inserts the rods each pour has due (a rod that
    /// finds no room waits for the next step), then removes the rods whose centre is in a
    /// sink. Errors: a poured rod that fits the pour's region in no orientation, named by
    /// the pour.
    pub fn before_step(&mut self, world: &mut RodWorld) -> Result<(), DemError> {
        for (name, pourer) in &mut self.pours {
            if pourer.is_done() {
                continue;
            }
            pourer.pour(world).map_err(|e| match e {
                InsertError::Invalid(e) => e,
                other => DemError::refused(name.as_str(), other.to_string()),
            })?;
        }
        for (_, sink) in &mut self.sinks {
            sink.apply(world)?;
        }
        Ok(())
    }

    /// After a step (and once before the first): the measurements and sink totals due at
    /// the world's time.
    pub fn after_step(&mut self, world: &RodWorld) {
        let t = world.time();
        for (_, sink) in &mut self.sinks {
            sink.record(t);
        }
        for (_, recorder) in &mut self.recorders {
            recorder.sample(world);
        }
    }

    /// What a resumed run needs to continue as the unbroken run would (see [`BulkState`]).
    pub fn state(&self) -> BulkState {
        BulkState {
            poured: self.pours.iter().map(|(_, p)| p.poured()).collect(),
            sinks: self.sinks.iter().map(|(_, s)| s.state()).collect(),
            measurements: self.recorders.iter().map(|(_, r)| r.state()).collect(),
        }
    }

    /// Continues from a [`BulkRun::state`] of the same scene; refused if its counts differ.
    pub fn set_state(&mut self, state: &BulkState) -> Result<(), String> {
        let counts = [
            (self.pours.len(), state.poured.len(), "pours"),
            (self.sinks.len(), state.sinks.len(), "sinks"),
            (
                self.recorders.len(),
                state.measurements.len(),
                "measurements",
            ),
        ];
        for (have, saved, what) in counts {
            if have != saved {
                return Err(format!(
                    "the checkpoint holds {saved} {what}, the scene {have}"
                ));
            }
        }
        for ((_, p), n) in self.pours.iter_mut().zip(&state.poured) {
            p.set_poured(*n);
        }
        for ((_, s), saved) in self.sinks.iter_mut().zip(&state.sinks) {
            s.set_state(saved);
        }
        for ((_, r), saved) in self.recorders.iter_mut().zip(&state.measurements) {
            r.set_state(saved);
        }
        Ok(())
    }

    /// What the run's bulk actions did.
    pub fn summary(&self) -> BulkSummary {
        files::summary(self)
    }

    /// Writes the files of the module doc into `dir` (created if needed); returns their
    /// paths.
    pub fn finish(&self, dir: &Path, world: &RodWorld) -> Result<Vec<PathBuf>, OutputError> {
        if self.is_empty() {
            return Ok(Vec::new());
        }
        std::fs::create_dir_all(dir).map_err(|source| OutputError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        files::write_all(self, dir, world)
    }
}
