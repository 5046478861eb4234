//! Pouring: rods inserted at a steady rate over a time window, each batch placed clear of the
//! rods already in the world.
//!
//! Rod k is due at `start + k / rate` (for every k with that time before `end`) and is drawn
//! from stream k of the seed, so the k-th rod has the same properties whatever the call
//! interval; its centre is the first candidate of its stream that fits the world as it is at
//! the call (so in a world that does not move between calls, the rods are the same bit for bit
//! whatever the interval). A due rod that finds no room in `max_attempts` stays due and is
//! tried again at the next call, when the rods below may have moved away; the rods after it
//! wait for it, so the order is kept.

use super::{
    check_common, push_world_axes, resolve_obstacles, rod_stream, InsertError, Obstacle,
    ObstacleSpec, Placement, Placer, RodDistribution, RodsSpec,
};
use crate::app::region::Region;
use crate::contact::geometry::RodAxis;
use crate::error::DemError;
use crate::material::MaterialSet;
use crate::pipeline::RodHandle;
use crate::world::RodWorld;

/// Default for a pour's `max_attempts`: attempts per due rod per call.
pub const DEFAULT_POUR_ATTEMPTS: u64 = 1000;

/// A pour, as written in scene files. Defaults: `start` 0 s, `seed` 0, `clearance` 0,
/// `max_attempts` [`DEFAULT_POUR_ATTEMPTS`], `avoid` none, `avoid_walls` true.
///
/// ```json
/// { "region": { "box": { "min": [0, 0, 0.1], "max": [0.05, 0.05, 0.12] } },
///   "rate": 2000, "start": 0, "end": 0.5,
///   "rods": { "radius": 1e-3, "length": 4e-3, "material": "brass",
///             "velocity": [0, 0, -0.5] },
///   "seed": 3 }
/// ```
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PourSpec {
    /// Where the rods appear.
    pub region: Region,
    /// Rods per second, > 0.
    pub rate: f64,
    /// Time of the first rod (s).
    #[serde(default)]
    pub start: f64,
    /// No rod is due at or after this time (s), > start.
    pub end: f64,
    /// The rods' properties.
    pub rods: RodsSpec,
    /// Seed of the random streams.
    #[serde(default)]
    pub seed: u64,
    /// Gap kept from the boundary, obstacles and rods (m), >= 0.
    #[serde(default)]
    pub clearance: f64,
    /// Attempts per due rod at each call, >= 1.
    #[serde(default = "default_pour_attempts")]
    pub max_attempts: u64,
    /// Extra planes and boxes to keep clear of.
    #[serde(default)]
    pub avoid: Vec<ObstacleSpec>,
    /// Whether the world's DEM walls are kept clear of too.
    #[serde(default = "super::yes")]
    pub avoid_walls: bool,
}

fn default_pour_attempts() -> u64 {
    DEFAULT_POUR_ATTEMPTS
}

/// What one call to [`Pourer::pour`] did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PourReport {
    /// Rods inserted by this call.
    pub inserted: usize,
    /// Rods due but not yet placed (no room found this call).
    pub waiting: usize,
    /// Rods inserted so far.
    pub total: usize,
}

/// A pour in progress (see the module doc).
#[derive(Clone, Debug)]
pub struct Pourer {
    region: Region,
    rate: f64,
    start: f64,
    count: u64,
    rods: RodDistribution,
    seed: u64,
    clearance: f64,
    max_attempts: u64,
    obstacles: Vec<Obstacle>,
    avoid_walls: bool,
    next: u64,
    placer: Placer,
    existing: Vec<RodAxis>,
    all_obstacles: Vec<Obstacle>,
    inserted: Vec<RodHandle>,
}

impl PourSpec {
    /// The checked pour; field names start with `what`.
    pub fn resolve(&self, materials: &MaterialSet, what: &str) -> Result<Pourer, DemError> {
        let (region, clearance, max_attempts) =
            check_common(&self.region, self.clearance, self.max_attempts, what)?;
        if !(self.rate > 0.0 && self.rate.is_finite()) {
            return Err(DemError::invalid(
                format!("{what}.rate"),
                self.rate,
                "must be a positive number of rods per second",
            ));
        }
        if !self.start.is_finite() {
            return Err(DemError::invalid(
                format!("{what}.start"),
                self.start,
                "must be a finite time in seconds",
            ));
        }
        if !(self.end > self.start && self.end.is_finite()) {
            return Err(DemError::invalid(
                format!("{what}.end"),
                self.end,
                &format!("must be a finite time after start = {} s", self.start),
            ));
        }
        // Every k with start + k / rate < end; a count beyond the limit is refused before it
        // is counted out (at 1e20 rods a second it would not fit in the counter)
        let span = (self.end - self.start) * self.rate;
        if span.is_nan() || span > super::MAX_RODS_PER_INSERTION as f64 + 1.0 {
            return Err(too_many_rods(self, what, span));
        }
        let mut count = span.ceil().max(0.0) as u64;
        while count > 0 && due_time(self.start, self.rate, count - 1) >= self.end {
            count -= 1;
        }
        while due_time(self.start, self.rate, count) < self.end {
            count += 1;
        }
        if count > super::MAX_RODS_PER_INSERTION {
            return Err(too_many_rods(self, what, count as f64));
        }
        Ok(Pourer {
            region,
            rate: self.rate,
            start: self.start,
            count,
            rods: self.rods.resolve(materials, &format!("{what}.rods"))?,
            seed: self.seed,
            clearance,
            max_attempts,
            obstacles: resolve_obstacles(&self.avoid, what)?,
            avoid_walls: self.avoid_walls,
            next: 0,
            placer: Placer::default(),
            existing: Vec::new(),
            all_obstacles: Vec::new(),
            inserted: Vec::new(),
        })
    }
}

/// The error of a pour of `count` rods, more than [`super::MAX_RODS_PER_INSERTION`].
fn too_many_rods(spec: &PourSpec, what: &str, count: f64) -> DemError {
    DemError::invalid(
        format!("{what}.rate"),
        spec.rate,
        &format!(
            "pours {count:.0} rods from {} s to {} s: at most {} a pour",
            spec.start,
            spec.end,
            super::MAX_RODS_PER_INSERTION
        ),
    )
}

fn due_time(start: f64, rate: f64, k: u64) -> f64 {
    start + k as f64 / rate
}

impl Pourer {
    /// Rods the whole pour inserts.
    pub fn total(&self) -> u64 {
        self.count
    }

    /// The kinds of rod (shape, material) that bound the pour's step: every corner of its
    /// (radius, length) range with every material it can draw (see
    /// [`RodDistribution::corner_kinds`]).
    pub fn kinds(&self) -> Vec<(crate::rod::RodShape, crate::material::MaterialId)> {
        self.rods.corner_kinds()
    }

    /// Rods inserted so far.
    pub fn poured(&self) -> u64 {
        self.next
    }

    /// Whether every rod has been inserted.
    pub fn is_done(&self) -> bool {
        self.next >= self.count
    }

    /// The time rod `k` is due (s).
    pub fn due_time(&self, k: u64) -> f64 {
        due_time(self.start, self.rate, k)
    }

    /// Rods due by `time` (s), inserted or not: the first k from the rods poured on whose due
    /// time is after `time`. In O(1), not a walk over the rods due (a pour that falls behind
    /// has many): the estimate `(time - start) rate` is set right by the due times themselves,
    /// which never decrease with k.
    pub fn due_by(&self, time: f64) -> u64 {
        let estimate = ((time - self.start) * self.rate).floor() + 1.0;
        let mut n = if estimate > 0.0 {
            (estimate as u64).min(self.count)
        } else {
            0
        };
        while n > 0 && self.due_time(n - 1) > time {
            n -= 1;
        }
        while n < self.count && self.due_time(n) <= time {
            n += 1;
        }
        n.max(self.next)
    }

    /// Continues a pour that had inserted `poured` rods (see [`Pourer::poured`]): all a
    /// resumed run needs, as each rod's random stream is drawn from the seed and its index
    /// and the placer's buffers are refilled at each call.
    pub fn set_poured(&mut self, poured: u64) {
        self.next = poured.min(self.count);
        self.inserted.clear();
    }

    /// The handles of the rods the last call inserted.
    pub fn last_inserted(&self) -> &[RodHandle] {
        &self.inserted
    }

    /// Inserts the rods due by the world's time since the last call.
    pub fn pour(&mut self, world: &mut RodWorld) -> Result<PourReport, InsertError> {
        let time = world.time();
        self.pour_at(time, world)
    }

    /// Inserts the rods due by `time` (s). Costs nothing when no rod is due; otherwise one
    /// pass over the world's rods to lay the grid, then O(1) per attempt. The buffers are
    /// kept between calls.
    pub fn pour_at(&mut self, time: f64, world: &mut RodWorld) -> Result<PourReport, InsertError> {
        self.inserted.clear();
        let due = self.due_by(time);
        if due == self.next {
            return Ok(PourReport {
                inserted: 0,
                waiting: 0,
                total: self.next as usize,
            });
        }
        self.existing.clear();
        push_world_axes(world, &mut self.existing);
        self.all_obstacles.clear();
        self.all_obstacles.extend_from_slice(&self.obstacles);
        if self.avoid_walls {
            super::obstacle::push_world_obstacles(world, &mut self.all_obstacles);
        }
        let largest = self.rods.largest();
        self.placer.reset(
            &self.region,
            largest.length + 2.0 * largest.radius,
            self.clearance,
            &self.existing,
        );
        while self.next < due {
            let mut rng = rod_stream(self.seed, self.next);
            let rod = self.rods.draw(&mut rng);
            match self.placer.place(
                &rod,
                &self.rods,
                &self.region,
                &self.all_obstacles,
                self.clearance,
                self.max_attempts,
                &mut rng,
            ) {
                Placement::Placed(builder, _) => {
                    self.inserted.push(world.insert_rod(builder)?);
                    self.next += 1;
                }
                Placement::Jammed => break,
                Placement::DoesNotFit => {
                    return Err(InsertError::DoesNotFit {
                        index: self.next as usize,
                        radius: rod.shape.radius,
                        length: rod.shape.length,
                        clearance: self.clearance,
                        attempts: self.max_attempts,
                    })
                }
            }
        }
        Ok(PourReport {
            inserted: self.inserted.len(),
            waiting: (due - self.next) as usize,
            total: self.next as usize,
        })
    }
}
