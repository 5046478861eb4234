//! [`ImpactLog`]: every contact of a run from its first step to its last, never sampled.
//!
//! Feed it each step's contact records ([`crate::DemPipeline::contacts`]); it keeps one
//! running record per touching pair of bodies, keyed by the pair (a rod and a rod, or a rod
//! and a wall: the parts of one wall, such as a mesh's triangles, count as one contact, their
//! normal forces added), and closes it at the first step the pair is no longer in contact.
//! Each [`Impact`] holds the patterns seen, the approach speed at the first step, the
//! duration, the peak normal force and overlap, and the separation speed at the last step.
//!
//! Cost: a hash look-up per contact per step and a pass over the open contacts; memory grows
//! with the number of contacts open at once and the number finished (amortised), nothing is
//! allocated per step otherwise.

use crate::contact::ContactPattern;
use crate::pipeline::{ContactOther, ContactRecord};
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// The second body of an impact.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
pub enum Partner {
    /// A rod, by index.
    Rod(u32),
    /// A wall, by index (any of its faces, edges and vertices).
    Wall(u32),
}

impl std::fmt::Display for Partner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Partner::Rod(i) => write!(f, "rod{i}"),
            Partner::Wall(i) => write!(f, "wall{i}"),
        }
    }
}

/// A set of contact patterns.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
pub struct PatternSet(u8);

impl PatternSet {
    /// Adds a pattern.
    pub fn insert(&mut self, pattern: ContactPattern) {
        self.0 |= 1 << pattern.index();
    }

    /// Whether the set holds `pattern`.
    pub fn contains(&self, pattern: ContactPattern) -> bool {
        self.0 & (1 << pattern.index()) != 0
    }

    /// The patterns, in the paper's order.
    pub fn iter(&self) -> impl Iterator<Item = ContactPattern> + '_ {
        ContactPattern::ALL
            .into_iter()
            .filter(|p| self.contains(*p))
    }
}

impl std::fmt::Display for PatternSet {
    /// The names joined by `+`, e.g. `cylinder_wall+cap_wall`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for (k, p) in self.iter().enumerate() {
            if k > 0 {
                f.write_str("+")?;
            }
            f.write_str(p.name())?;
        }
        Ok(())
    }
}

/// One contact between two bodies, from its first step to its last.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Impact {
    /// The rod (the first body of the pipeline's records).
    pub rod: u32,
    /// The other body.
    pub other: Partner,
    /// Time of the first step in contact (s): the positions the contact was first found at.
    pub start: f64,
    /// Time of the last step in contact (s).
    pub end: f64,
    /// Steps in contact.
    pub steps: u64,
    /// How long the contact lasted (s): the sum of the steps it was found in.
    pub duration: f64,
    /// The patterns seen during the contact.
    pub patterns: PatternSet,
    /// Approach speed of the contact points at the first step (m/s, positive when closing).
    pub impact_speed: f64,
    /// Separation speed of the contact points at the last step (m/s, positive when
    /// separating).
    pub rebound_speed: f64,
    /// Largest normal force (N), the parts of one wall added.
    pub peak_normal_force: f64,
    /// Time of the largest normal force (s).
    pub peak_time: f64,
    /// Largest overlap (m).
    pub peak_overlap: f64,
    /// Whether the contact ended (false: still in contact when the log was closed).
    pub ended: bool,
}

/// The running records of the open contacts and the finished ones (see the
/// [module](self) documentation).
///
/// It serialises (for a run's checkpoints) without its index, which is rebuilt on reading.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
#[serde(from = "LogState")]
pub struct ImpactLog {
    open: Vec<Impact>,
    /// For each open impact: the step it was last seen, and its normal force then.
    seen: Vec<(u64, f64)>,
    #[serde(skip)]
    index: HashMap<u64, usize, BuildHasherDefault<PairHasher>>,
    /// For the k-th contact of the last step, the slot it went to: a pair in contact keeps its
    /// place in the step's list, so this finds its slot without a hash lookup (checked by the
    /// key, the index decides otherwise).
    #[serde(skip)]
    hints: Vec<usize>,
    finished: Vec<Impact>,
    step: u64,
}

impl ImpactLog {
    /// An empty log.
    pub fn new() -> Self {
        Self::default()
    }

    /// Takes in one step's contacts, found at the positions of time `time` (s) for a step
    /// `dt` (s): each pair's record is opened or updated, and the records of pairs no longer
    /// in contact are finished.
    pub fn record(&mut self, time: f64, dt: f64, contacts: &[ContactRecord]) {
        self.step += 1;
        if self.hints.len() < contacts.len() {
            self.hints.resize(contacts.len(), usize::MAX);
        }
        for (k, c) in contacts.iter().enumerate() {
            let other = match c.other {
                ContactOther::Rod(j) => Partner::Rod(j),
                ContactOther::Wall(w, _) => Partner::Wall(w),
            };
            let f = &c.forces;
            let hinted = self
                .open
                .get(self.hints[k])
                .is_some_and(|o| o.rod == c.rod1 && o.other == other);
            if !hinted {
                self.hints[k] = self.slot(c.rod1, other, time, f.approach_speed);
            }
            let slot = self.hints[k];
            let impact = &mut self.open[slot];
            let seen = &mut self.seen[slot];
            if seen.0 == self.step {
                seen.1 += f.normal_force;
            } else {
                *seen = (self.step, f.normal_force);
                impact.steps += 1;
                impact.duration += dt;
            }
            impact.end = time;
            impact.patterns.insert(f.pattern);
            impact.rebound_speed = -f.approach_speed;
            impact.peak_overlap = impact.peak_overlap.max(f.overlap);
        }
        let mut i = 0;
        while i < self.open.len() {
            let (step, force) = self.seen[i];
            if step == self.step {
                let impact = &mut self.open[i];
                if force > impact.peak_normal_force {
                    impact.peak_normal_force = force;
                    impact.peak_time = time;
                }
                i += 1;
            } else {
                self.close(i, true);
            }
        }
    }

    /// The slot of the pair's open impact, opened now (at `time`, approaching at
    /// `approach_speed`) if it has none.
    fn slot(&mut self, rod: u32, other: Partner, time: f64, approach_speed: f64) -> usize {
        *self.index.entry(key(rod, other)).or_insert_with(|| {
            self.open.push(Impact {
                rod,
                other,
                start: time,
                end: time,
                steps: 0,
                duration: 0.0,
                patterns: PatternSet::default(),
                impact_speed: approach_speed,
                rebound_speed: -approach_speed,
                peak_normal_force: 0.0,
                peak_time: time,
                peak_overlap: 0.0,
                ended: false,
            });
            self.seen.push((0, 0.0));
            self.open.len() - 1
        })
    }

    /// Moves open impact `i` to the finished ones.
    fn close(&mut self, i: usize, ended: bool) {
        let mut impact = self.open.swap_remove(i);
        self.seen.swap_remove(i);
        self.index.remove(&key(impact.rod, impact.other));
        if let Some(moved) = self.open.get(i) {
            self.index.insert(key(moved.rod, moved.other), i);
        }
        impact.ended = ended;
        self.finished.push(impact);
    }

    /// The contacts still open.
    pub fn open(&self) -> &[Impact] {
        &self.open
    }

    /// The contacts that ended, in the order they ended.
    pub fn finished(&self) -> &[Impact] {
        &self.finished
    }

    /// Every contact, open ones included (marked `ended: false`), sorted by start time,
    /// then rod, then the other body.
    pub fn into_impacts(mut self) -> Vec<Impact> {
        while !self.open.is_empty() {
            self.close(self.open.len() - 1, false);
        }
        let mut all = self.finished;
        all.sort_by(|a, b| {
            a.start
                .total_cmp(&b.start)
                .then(a.rod.cmp(&b.rod))
                .then(a.other.cmp(&b.other))
        });
        all
    }
}

/// An [`ImpactLog`] as read from a checkpoint, before its index is rebuilt.
#[derive(serde::Deserialize)]
struct LogState {
    open: Vec<Impact>,
    seen: Vec<(u64, f64)>,
    finished: Vec<Impact>,
    step: u64,
}

impl From<LogState> for ImpactLog {
    fn from(s: LogState) -> Self {
        let index = s
            .open
            .iter()
            .enumerate()
            .map(|(i, impact)| (key(impact.rod, impact.other), i))
            .collect();
        ImpactLog {
            open: s.open,
            seen: s.seen,
            index,
            hints: Vec::new(),
            finished: s.finished,
            step: s.step,
        }
    }
}

/// One number per pair: the rod, whether the other is a wall, and its index.
fn key(rod: u32, other: Partner) -> u64 {
    let (wall, index) = match other {
        Partner::Rod(j) => (0, j),
        Partner::Wall(w) => (1, w),
    };
    (u64::from(rod) << 33) | (wall << 32) | u64::from(index)
}

/// A multiplicative hash of the one `u64` key (the default SipHash costs more than the
/// rest of the look-up).
#[derive(Clone, Copy, Debug, Default)]
pub struct PairHasher(u64);

impl Hasher for PairHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }

    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    }
}
