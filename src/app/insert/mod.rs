//! Insertion of rods: random sequential addition (RSA) inside a [`Region`], by count or up to
//! a target volume fraction, never overlapping each other, rods already there, the region's
//! boundary (which plays the walls) or extra obstacles; and pouring at a rate ([`Pourer`]).
//!
//! **Method.** Rod k's properties (shape, material, axis, velocity) come from its own random
//! stream: ChaCha8 seeded with the insertion's seed, stream number k (rand_chacha's
//! `set_stream`), so the k-th rod is the same rod whatever happens to the others. Its centre
//! is then drawn uniformly among the centres that keep the whole rod inside the region with
//! the clearance ([`Region::centre_sampler`]: exact for a box and a cylinder, so no attempt
//! is wasted on the boundary), and accepted if it keeps the clearance from every obstacle and
//! every rod; overlaps are tested in a uniform grid ([`grid::RodGrid`]) whose cells are at
//! least the largest reach between two rods, so one attempt costs O(1) whatever the number of
//! rods. A rod that finds no place in `max_attempts` attempts stops the insertion with
//! [`InsertError::Jammed`], which says how far it got. A rod whose drawn axis cannot fit the
//! region at all (longer than the region in that direction) draws a new axis, counted as an
//! attempt: only then are orientations biased, towards those that fit.
//!
//! **Clearance.** The same gap (m, default 0) is kept from the region's boundary, obstacles
//! and other rods.
//!
//! **Determinism.** Same seed, same spec, same existing rods: the same rods, bit for bit
//! (on the same platform: the Gaussian uses `exp` and `ln` of the C library). The crate
//! versions are pinned in Cargo.toml (rand 0.9.2, rand_chacha 0.9.0, rand_distr 0.5.1).

pub mod distribution;
pub mod grid;
pub mod obstacle;
mod pour;

pub use distribution::{
    Draw, DrawnMaterial, DrawnNumber, DrawnRod, MaterialDraw, OrientationSpec, RodDistribution,
    RodsSpec,
};
pub use obstacle::{world_obstacles, Obstacle, ObstacleSpec};
pub use pour::{PourReport, PourSpec, Pourer, DEFAULT_POUR_ATTEMPTS};

use crate::app::region::Region;
use crate::contact::geometry::RodAxis;
use crate::error::DemError;
use crate::material::MaterialSet;
use crate::pipeline::RodHandle;
use crate::rod::RodBuilder;
use crate::world::RodWorld;
use grid::RodGrid;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Default for `max_attempts`: failed placements of one rod before giving up.
pub const DEFAULT_MAX_ATTEMPTS: u64 = 10_000;

/// The most `max_attempts` a scene may give: a rod that finds no place costs that many
/// attempts (about a microsecond each) before the insertion stops, or, in a pour, at every
/// step it waits; above a million a region with no room looks like a hang.
pub const MAX_ATTEMPTS_LIMIT: u64 = 1_000_000;

/// The most rods one insertion or pour may place: each rod holds some 2 kB of rapier and DEM
/// state, so ten million is about the memory of a large workstation.
pub const MAX_RODS_PER_INSERTION: u64 = 10_000_000;

/// An insertion, as written in scene files: exactly one of `count` and `volume_fraction`.
/// Defaults: `seed` 0, `clearance` 0, `max_attempts` [`DEFAULT_MAX_ATTEMPTS`], `avoid` none,
/// `avoid_walls` true.
///
/// ```json
/// { "region": { "box": { "min": [0, 0, 0], "max": [0.1, 0.1, 0.2] } },
///   "volume_fraction": 0.1,
///   "rods": { "radius": 1e-3, "length": { "uniform": { "min": 2e-3, "max": 4e-3 } },
///             "material": "brass", "orientation": "isotropic" },
///   "seed": 7 }
/// ```
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InsertSpec {
    /// Where the rods go; a rod is accepted only wholly inside, with the clearance.
    pub region: Region,
    /// Number of rods.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub count: Option<usize>,
    /// Target volume fraction of the inserted rods in the region, in (0, 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub volume_fraction: Option<f64>,
    /// The rods' properties.
    pub rods: RodsSpec,
    /// Seed of the random streams.
    #[serde(default)]
    pub seed: u64,
    /// Gap kept from the boundary, the obstacles and other rods (m), >= 0.
    #[serde(default)]
    pub clearance: f64,
    /// Failed placements of one rod before the insertion gives up, >= 1.
    #[serde(default = "default_max_attempts")]
    pub max_attempts: u64,
    /// Extra planes and boxes to keep clear of.
    #[serde(default)]
    pub avoid: Vec<ObstacleSpec>,
    /// Whether the world's DEM walls are kept clear of too (by [`Insertion::insert_into`]).
    #[serde(default = "yes")]
    pub avoid_walls: bool,
}

fn default_max_attempts() -> u64 {
    DEFAULT_MAX_ATTEMPTS
}

fn yes() -> bool {
    true
}

/// How many rods an insertion adds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Amount {
    /// This many.
    Count(usize),
    /// Until the inserted rods fill this fraction of the region: rod k is added while the
    /// volume so far plus half of rod k's stays within the target, so the result is within
    /// half the largest rod's volume (over the region's) of the target.
    VolumeFraction(f64),
}

/// A checked insertion.
#[derive(Clone, Debug, PartialEq)]
pub struct Insertion {
    /// The region (checked).
    pub region: Region,
    /// How many rods.
    pub amount: Amount,
    /// The rods' properties.
    pub rods: RodDistribution,
    /// Seed.
    pub seed: u64,
    /// Gap (m).
    pub clearance: f64,
    /// Failed placements of one rod before giving up.
    pub max_attempts: u64,
    /// Obstacles from the spec.
    pub obstacles: Vec<Obstacle>,
    /// Whether the world's walls are avoided too.
    pub avoid_walls: bool,
}

/// Why an insertion stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InsertError {
    /// Bad input, named by field.
    #[error(transparent)]
    Invalid(#[from] DemError),
    /// A rod found no free place.
    #[error(
        "insertion gave up: rod {placed} found no free place in {attempts} attempts; placed {placed} {goal} \
         (volume fraction {volume_fraction:.4} of the region)"
    )]
    Jammed {
        /// Rods placed before the one that failed.
        placed: usize,
        /// What was asked: `of N rods` or `rods of the target volume fraction F`.
        goal: String,
        /// Volume fraction of the rods placed (of this insertion).
        volume_fraction: f64,
        /// Attempts made for the failing rod.
        attempts: u64,
    },
    /// A rod cannot fit inside the region in any orientation tried.
    #[error(
        "insertion gave up: rod {index} (radius {radius} m, length {length} m) cannot fit inside the region \
         with clearance {clearance} m in any of {attempts} orientations drawn"
    )]
    DoesNotFit {
        /// The rod.
        index: usize,
        /// Its radius (m).
        radius: f64,
        /// Its length (m).
        length: f64,
        /// The clearance (m).
        clearance: f64,
        /// Orientations tried.
        attempts: u64,
    },
}

impl InsertSpec {
    /// The checked insertion; field names start with `what` (e.g. `insert[0]`).
    pub fn resolve(&self, materials: &MaterialSet, what: &str) -> Result<Insertion, DemError> {
        let amount = match (self.count, self.volume_fraction) {
            (Some(0), None) => {
                return Err(DemError::invalid(
                    format!("{what}.count"),
                    0,
                    "must be at least 1",
                ))
            }
            (Some(n), None) if n as u64 > MAX_RODS_PER_INSERTION => {
                return Err(DemError::invalid(
                    format!("{what}.count"),
                    n,
                    &format!("must be at most {MAX_RODS_PER_INSERTION}"),
                ))
            }
            (Some(n), None) => Amount::Count(n),
            (None, Some(f)) if f > 0.0 && f < 1.0 => Amount::VolumeFraction(f),
            (None, Some(f)) => {
                return Err(DemError::invalid(
                    format!("{what}.volume_fraction"),
                    f,
                    "must be in (0, 1)",
                ))
            }
            _ => {
                // both given, or neither: name what was given, as the scene spells it
                let given = match (self.count, self.volume_fraction) {
                    (Some(c), Some(f)) => format!("{c} with volume_fraction = {f}"),
                    _ => "absent, and so is volume_fraction".to_string(),
                };
                return Err(DemError::invalid(
                    format!("{what}.count"),
                    given,
                    "give exactly one of count and volume_fraction",
                ));
            }
        };
        let (region, clearance, max_attempts) =
            check_common(&self.region, self.clearance, self.max_attempts, what)?;
        let rods = self.rods.resolve(materials, &format!("{what}.rods"))?;
        if let Amount::VolumeFraction(f) = amount {
            // the most rods the fraction can take: the region filled with the smallest rods
            let smallest = rods
                .corner_kinds()
                .iter()
                .map(|(shape, _)| shape.volume())
                .fold(f64::INFINITY, f64::min);
            let most = f * region.volume() / smallest;
            if most.is_nan() || most > MAX_RODS_PER_INSERTION as f64 {
                return Err(DemError::invalid(
                    format!("{what}.volume_fraction"),
                    f,
                    &format!(
                        "asks for up to {most:.3e} rods of the smallest size in the region: at \
                         most {MAX_RODS_PER_INSERTION}"
                    ),
                ));
            }
        }
        Ok(Insertion {
            region,
            amount,
            rods,
            seed: self.seed,
            clearance,
            max_attempts,
            obstacles: resolve_obstacles(&self.avoid, what)?,
            avoid_walls: self.avoid_walls,
        })
    }
}

pub(crate) fn check_common(
    region: &Region,
    clearance: f64,
    max_attempts: u64,
    what: &str,
) -> Result<(Region, f64, u64), DemError> {
    let region = region.checked(&format!("{what}.region"))?;
    if !(clearance >= 0.0 && clearance.is_finite()) {
        return Err(DemError::invalid(
            format!("{what}.clearance"),
            clearance,
            "must be a length >= 0 in metres",
        ));
    }
    if !(1..=MAX_ATTEMPTS_LIMIT).contains(&max_attempts) {
        return Err(DemError::invalid(
            format!("{what}.max_attempts"),
            max_attempts,
            &format!("must be from 1 to {MAX_ATTEMPTS_LIMIT}"),
        ));
    }
    Ok((region, clearance, max_attempts))
}

pub(crate) fn resolve_obstacles(
    avoid: &[ObstacleSpec],
    what: &str,
) -> Result<Vec<Obstacle>, DemError> {
    avoid
        .iter()
        .enumerate()
        .map(|(i, o)| o.resolve(&format!("{what}.avoid[{i}]")))
        .collect()
}

/// Rod k's random stream.
pub(crate) fn rod_stream(seed: u64, k: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(k);
    rng
}

/// The axis segments of the world's rods (removed rods left out).
pub fn world_rod_axes(world: &RodWorld) -> Vec<RodAxis> {
    let mut out = Vec::with_capacity(world.dem.rod_count());
    push_world_axes(world, &mut out);
    out
}

pub(crate) fn push_world_axes(world: &RodWorld, out: &mut Vec<RodAxis>) {
    for (h, shape, _) in world.dem.rods() {
        if let Some(rb) = world.physics.bodies.get(h.body) {
            let pose = rb.position();
            out.push(RodAxis {
                center: pose.translation,
                axis: pose.rotation * rapier3d_f64::math::Vector::Z,
                half_length: 0.5 * shape.length,
                radius: shape.radius,
            });
        }
    }
}

/// The placement machinery shared by [`Insertion`] and [`Pourer`]: the grid over the region,
/// with the rods already there.
#[derive(Clone, Debug, Default)]
pub(crate) struct Placer {
    grid: RodGrid,
}

/// What one rod's placement came to.
#[allow(clippy::large_enum_variant)] // one per placement attempt, never stored
pub(crate) enum Placement {
    Placed(RodBuilder, RodAxis),
    Jammed,
    DoesNotFit,
}

impl Placer {
    /// Lays the grid over `region` for new rods no larger than `largest_extent` (m, L + 2r)
    /// and adds the `existing` rods that could touch them.
    pub fn reset(
        &mut self,
        region: &Region,
        largest_extent: f64,
        clearance: f64,
        existing: &[RodAxis],
    ) {
        let (lo, hi) = region.bounds();
        let near = |a: &RodAxis, grow: f64| {
            let e = a.half_length + a.radius + grow;
            (0..3).all(|k| a.center[k] + e >= lo[k] && a.center[k] - e <= hi[k])
        };
        let grow = 0.5 * largest_extent + clearance;
        let existing_extent = existing
            .iter()
            .filter(|a| near(a, grow))
            .map(|a| 2.0 * (a.half_length + a.radius))
            .fold(0.0, f64::max);
        let reach = 0.5 * (largest_extent + largest_extent.max(existing_extent)) + clearance;
        self.grid.reset(lo, hi, reach);
        for a in existing {
            if near(a, grow) {
                self.grid.insert(*a);
            }
        }
    }

    /// Places one drawn rod, drawing its centres from `rng`.
    #[allow(clippy::too_many_arguments)] // the insertion's rules, passed apart so Pourer can lend its buffers
    pub fn place(
        &mut self,
        rod: &DrawnRod,
        dist: &RodDistribution,
        region: &Region,
        obstacles: &[Obstacle],
        clearance: f64,
        max_attempts: u64,
        rng: &mut ChaCha8Rng,
    ) -> Placement {
        let (half, r) = (0.5 * rod.shape.length, rod.shape.radius);
        let mut axis = rod.axis;
        let mut sampler = region.centre_sampler(axis, half, r + clearance);
        let mut fitted = sampler.is_some();
        for _ in 0..max_attempts {
            let Some(s) = sampler else {
                axis = dist.redraw_axis(rng);
                sampler = region.centre_sampler(axis, half, r + clearance);
                fitted |= sampler.is_some();
                continue;
            };
            let center = s.sample(&mut || rng.random::<f64>());
            let candidate = RodAxis {
                center,
                axis,
                half_length: half,
                radius: r,
            };
            if obstacles.iter().all(|o| o.is_clear(&candidate, clearance))
                && !self.grid.overlaps(&candidate, clearance)
            {
                self.grid.insert(candidate);
                let builder = RodBuilder::new(r, rod.shape.length, rod.material)
                    .translation(center)
                    .axis(axis)
                    .linvel(rod.linvel)
                    .angvel(rod.angvel)
                    .fixed(dist.fixed);
                return Placement::Placed(builder, candidate);
            }
        }
        if fitted {
            Placement::Jammed
        } else {
            Placement::DoesNotFit
        }
    }
}

impl Insertion {
    /// Half the largest rod's volume over the region's: how far a volume-fraction insertion
    /// may end from its target.
    pub fn volume_fraction_tolerance(&self) -> f64 {
        0.5 * self.rods.largest().volume() / self.region.volume()
    }

    /// The rods, placed clear of `existing` rods (axis segments) and of the obstacles
    /// (the spec's and `extra`, e.g. [`world_obstacles`]), with their axes. Pure: the world is
    /// not touched.
    pub fn generate(
        &self,
        existing: &[RodAxis],
        extra: &[Obstacle],
    ) -> Result<Vec<(RodBuilder, RodAxis)>, InsertError> {
        let obstacles: Vec<Obstacle> = self.obstacles.iter().chain(extra).cloned().collect();
        let largest = self.rods.largest();
        let mut placer = Placer::default();
        placer.reset(
            &self.region,
            largest.length + 2.0 * largest.radius,
            self.clearance,
            existing,
        );
        let region_volume = self.region.volume();
        let mut out = Vec::new();
        let mut volume = 0.0;
        for k in 0.. {
            if let Amount::Count(n) = self.amount {
                if k >= n {
                    break;
                }
            }
            let mut rng = rod_stream(self.seed, k as u64);
            let rod = self.rods.draw(&mut rng);
            if let Amount::VolumeFraction(f) = self.amount {
                if volume + 0.5 * rod.shape.volume() > f * region_volume {
                    break;
                }
            }
            match placer.place(
                &rod,
                &self.rods,
                &self.region,
                &obstacles,
                self.clearance,
                self.max_attempts,
                &mut rng,
            ) {
                Placement::Placed(b, a) => {
                    volume += rod.shape.volume();
                    out.push((b, a));
                }
                Placement::Jammed => {
                    return Err(InsertError::Jammed {
                        placed: k,
                        goal: match self.amount {
                            Amount::Count(n) => format!("of {n} rods"),
                            Amount::VolumeFraction(f) => {
                                format!("rods of the target volume fraction {f}")
                            }
                        },
                        volume_fraction: volume / region_volume,
                        attempts: self.max_attempts,
                    })
                }
                Placement::DoesNotFit => {
                    return Err(InsertError::DoesNotFit {
                        index: k,
                        radius: rod.shape.radius,
                        length: rod.shape.length,
                        clearance: self.clearance,
                        attempts: self.max_attempts,
                    })
                }
            }
        }
        Ok(out)
    }

    /// Generates the rods clear of the world's rods (and walls, if `avoid_walls`) and inserts
    /// them; nothing is inserted if the generation fails.
    pub fn insert_into(&self, world: &mut RodWorld) -> Result<Vec<RodHandle>, InsertError> {
        let existing = world_rod_axes(world);
        let walls = if self.avoid_walls {
            world_obstacles(world)
        } else {
            Vec::new()
        };
        let rods = self.generate(&existing, &walls)?;
        rods.into_iter()
            .map(|(b, _)| world.insert_rod(b).map_err(InsertError::from))
            .collect()
    }
}
