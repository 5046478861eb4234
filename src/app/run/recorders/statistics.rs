//! The statistics of `summary.json` gathered over every step: contact-steps per pattern, the
//! largest overlap, the first time each free rod touches a fixed one, the final positions.

use super::super::recorder::{Frame, Recorder};
use super::super::{RunError, RunResult};
use super::state_of;
use crate::contact::ContactPattern;
use crate::pipeline::ContactOther;
use crate::world::{ContactModel, RodWorld};
use rapier3d_f64::geometry::ColliderHandle;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

/// What the statistics carry (saved in checkpoints).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
struct Tally {
    counts: BTreeMap<String, u64>,
    largest_overlap: f64,
    /// For each rod present at the start, the first time it touched a fixed rod (s).
    time_to_fixed: Vec<Option<f64>>,
}

/// The summary's statistics.
#[derive(Default)]
pub struct Statistics {
    tally: Tally,
    /// Contact-steps per pattern (by [`ContactPattern::index`]) not yet added to
    /// `tally.counts`: counted by index in the per-step path, named when the tally is read.
    pending: [u64; ContactPattern::ALL.len()],
    /// Rod of each collider (rapier's contacts name colliders).
    rod_of: HashMap<ColliderHandle, usize>,
}

impl Statistics {
    /// Gathers over every step.
    pub fn new() -> Self {
        Self::default()
    }

    /// The tally with the pending pattern counts added to it.
    fn settle(&mut self) -> &Tally {
        for (pattern, count) in ContactPattern::ALL.iter().zip(&mut self.pending) {
            if *count > 0 {
                *self
                    .tally
                    .counts
                    .entry(pattern.name().to_string())
                    .or_default() += *count;
                *count = 0;
            }
        }
        &self.tally
    }

    fn touch(&mut self, frame: &Frame, a: usize, b: usize) {
        let fixed = &frame.rods.fixed;
        for (rod, other) in [(a, b), (b, a)] {
            let starts = rod < self.tally.time_to_fixed.len();
            if starts && !fixed[rod] && fixed[other] && self.tally.time_to_fixed[rod].is_none() {
                self.tally.time_to_fixed[rod] = Some(frame.time);
            }
        }
    }

    fn rapier_step(&mut self, frame: &Frame) {
        let world = frame.world;
        if self.rod_of.is_empty() {
            self.rod_of = rod_colliders(world);
        }
        let mut touching = Vec::new();
        for pair in world.physics.narrow_phase.contact_pairs() {
            for m in pair.manifolds() {
                if m.points.is_empty() {
                    continue;
                }
                *self.tally.counts.entry("rapier".to_string()).or_default() += 1;
                for p in &m.points {
                    self.tally.largest_overlap = self.tally.largest_overlap.max(-p.dist);
                }
            }
            let touches = pair
                .manifolds()
                .iter()
                .any(|m| m.points.iter().any(|q| q.dist <= 0.0));
            if let (true, Some(&a), Some(&b)) = (
                touches,
                self.rod_of.get(&pair.collider1),
                self.rod_of.get(&pair.collider2),
            ) {
                touching.push((a, b));
            }
        }
        for (a, b) in touching {
            self.touch(frame, a, b);
        }
    }
}

fn rod_colliders(world: &RodWorld) -> HashMap<ColliderHandle, usize> {
    world
        .dem
        .rods()
        .enumerate()
        .map(|(i, (h, _, _))| (h.collider, i))
        .collect()
}

impl Recorder for Statistics {
    fn name(&self) -> &'static str {
        "statistics"
    }

    fn files(&self) -> Vec<PathBuf> {
        Vec::new()
    }

    fn interval(&self) -> u64 {
        u64::MAX
    }

    fn start(&mut self, _dir: Option<&Path>, frame: &Frame) -> Result<(), RunError> {
        self.tally.time_to_fixed = vec![None; frame.rods.shapes.len()];
        Ok(())
    }

    fn resume(&mut self, dir: &Path, state: &serde_json::Value) -> Result<(), RunError> {
        self.tally = state_of(state, "tally", &dir.join("summary.json"))?;
        self.pending = Default::default();
        Ok(())
    }

    fn after_step(&mut self, frame: &Frame) -> Result<(), RunError> {
        if frame.world.contact_model() == ContactModel::Rapier {
            self.rapier_step(frame);
            return Ok(());
        }
        for c in frame.world.contacts() {
            self.pending[c.pattern().index()] += 1;
            self.tally.largest_overlap = self.tally.largest_overlap.max(c.forces.overlap);
            if let ContactOther::Rod(j) = c.other {
                self.touch(frame, c.rod1 as usize, j as usize);
            }
        }
        Ok(())
    }

    fn sample(&mut self, _frame: &Frame) -> Result<(), RunError> {
        Ok(())
    }

    fn flush(&mut self) -> Result<serde_json::Value, RunError> {
        Ok(serde_json::json!({ "tally": self.settle() }))
    }

    fn finish(&mut self, frame: &Frame, result: &mut RunResult) -> Result<(), RunError> {
        let s = &mut result.summary;
        s.contact_counts = self.settle().counts.clone();
        s.largest_overlap = self.tally.largest_overlap;
        s.final_positions = frame
            .world
            .dem
            .rods()
            .enumerate()
            .map(|(i, (h, _, _))| match frame.rods.present[i] {
                false => [f64::NAN; 3], // removed by a sink (null in JSON)
                true => frame.world.rod_body(h).translation().to_array(),
            })
            .collect();
        s.time_to_reach_fixed = self
            .tally
            .time_to_fixed
            .iter()
            .zip(&frame.rods.fixed)
            .filter(|(_, &f)| !f)
            .map(|(t, _)| *t)
            .collect();
        Ok(())
    }
}
