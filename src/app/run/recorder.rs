//! [`Recorder`]: one output of a run (a table, a series of frames, a plot, a statistic of
//! the summary), fed by the stepping loop and saved in checkpoints.
//!
//! The loop calls, in order: [`Recorder::start`] (a fresh run: create the files, write the
//! headers) or [`Recorder::resume`] (a resumed run: reopen the files cut back to the mark the
//! checkpoint saved); [`Recorder::after_step`] after every step; [`Recorder::sample`] at every
//! step that is a multiple of [`Recorder::interval`] (step 0 included), and once more at the
//! last step if [`Recorder::at_end`] and that step was not a multiple; [`Recorder::flush`] at
//! every checkpoint and at the end (write the buffers out; its return value is saved in the
//! checkpoint and handed back to `resume`); [`Recorder::finish`] at the end (whole-run files
//! such as plots, and the recorder's part of the summary), or [`Recorder::on_failure`] when an
//! error stops the run. A recorder writes only into the
//! run's folder, only the files [`Recorder::files`] names (the folder check refuses a folder
//! holding any of them, `--force` deletes them), and writes each file so that whatever
//! exists is valid if the program stops at any moment: whole files by temporary and rename,
//! tables in whole rows.
//!
//! Before any recorder samples at a step, the loop has checked that step's state (finite,
//! overlaps in bounds): a recorder never sees a state the run will refuse.
//!
//! Add a recorder by implementing this trait and registering it in
//! [`super::registry::recorders`].

use super::{RunError, RunResult};
use crate::pipeline::ContactOther;
use crate::rod::RodShape;
use crate::world::RodWorld;
use std::path::{Path, PathBuf};

/// What a recorder sees at a step boundary.
pub struct Frame<'a> {
    /// The world after the step.
    pub world: &'a RodWorld,
    /// The rods' shapes and kinds, by index.
    pub rods: &'a RodTable,
    /// Steps taken.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
}

impl<'a> Frame<'a> {
    /// The world as it stands: its steps and time.
    pub fn now(world: &'a RodWorld, rods: &'a RodTable) -> Self {
        Frame {
            world,
            rods,
            step: world.steps(),
            time: world.time(),
        }
    }
}

/// The rods of the world by index (shape, fixed, present), kept in step with the world by
/// the loop (rods may be added or removed during a run).
#[derive(Clone, Debug, Default)]
pub struct RodTable {
    /// Shape of each rod.
    pub shapes: Vec<RodShape>,
    /// Whether each rod is fixed.
    pub fixed: Vec<bool>,
    /// Whether each rod is still in the world.
    pub present: Vec<bool>,
    /// How many rods had been removed at the last refresh.
    removed: usize,
}

impl RodTable {
    /// The table of `world`'s rods.
    pub fn of(world: &RodWorld) -> Self {
        let mut table = RodTable::default();
        table.refresh(world);
        table
    }

    /// Brings the table up to date if rods were added or removed.
    pub fn refresh(&mut self, world: &RodWorld) {
        let removed = world.dem.removed_rods();
        if self.shapes.len() == world.dem.rod_count() && self.removed == removed {
            return;
        }
        self.removed = removed;
        self.shapes.clear();
        self.fixed.clear();
        self.present.clear();
        for (i, (h, shape, _)) in world.dem.rods().enumerate() {
            self.shapes.push(shape);
            let removed = world.dem.is_removed(i);
            self.present.push(!removed);
            self.fixed.push(
                !removed
                    && world
                        .physics
                        .bodies
                        .get(h.body)
                        .is_some_and(|b| !b.is_dynamic()),
            );
        }
    }

    /// The smaller radius of a contact's two bodies (m): the overlap's scale.
    pub fn contact_radius(&self, rod: u32, other: ContactOther) -> f64 {
        let r = self.shapes[rod as usize].radius;
        match other {
            ContactOther::Rod(j) => r.min(self.shapes[j as usize].radius),
            ContactOther::Wall(..) => r,
        }
    }
}

/// One output of a run (see the module doc).
pub trait Recorder {
    /// A short name, unique among the run's recorders: the key of its state in checkpoints
    /// and the name in its errors.
    fn name(&self) -> &'static str;

    /// The files and folders it writes, relative to the run's folder.
    fn files(&self) -> Vec<PathBuf>;

    /// Steps between samples (`u64::MAX`: no periodic sample).
    fn interval(&self) -> u64;

    /// Whether it also samples the last step of the run when that is not a multiple of its
    /// interval.
    fn at_end(&self) -> bool {
        false
    }

    /// Creates its files in `dir` (`None`: the run writes no files) at the start of a fresh
    /// run, before the first sample; `frame` is the initial state.
    fn start(&mut self, dir: Option<&Path>, frame: &Frame) -> Result<(), RunError>;

    /// Reopens its files in `dir` as they stood at a checkpoint whose [`Recorder::flush`]
    /// returned `state`.
    fn resume(&mut self, dir: &Path, state: &serde_json::Value) -> Result<(), RunError>;

    /// Called after every step (for statistics over every step; default: nothing).
    fn after_step(&mut self, _frame: &Frame) -> Result<(), RunError> {
        Ok(())
    }

    /// Records the state at a sample step.
    fn sample(&mut self, frame: &Frame) -> Result<(), RunError>;

    /// Writes what it buffered; returns what a resumed run needs to continue its files
    /// (`null` if nothing).
    fn flush(&mut self) -> Result<serde_json::Value, RunError>;

    /// Writes its whole-run files (plots) and its part of the result at the end of the run.
    fn finish(&mut self, frame: &Frame, result: &mut RunResult) -> Result<(), RunError>;

    /// Writes what a look at a run stopped by an error needs, after its last flush (default:
    /// nothing); `frame` is the state the run stopped in, which may not be finite.
    fn on_failure(&mut self, _frame: &Frame) -> Result<(), RunError> {
        Ok(())
    }
}
