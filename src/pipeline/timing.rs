//! The pipeline's time step: the laws between every pair of body kinds present and the step
//! they call for ([`crate::timestep`]), and the checks of a step given to
//! [`DemPipeline::configure`].

use super::DemPipeline;
use crate::error::{self, DemError, Problem};
use crate::material::MaterialId;
use crate::rod::RodShape;
use crate::timestep::{
    pattern_laws, BodyKind, PairTiming, PatternLaw, DEFAULT_STEP_FRACTION, MAX_STEP_FRACTION,
};
use crate::world::{PairLaws, TimeStepReport, MAX_TIMED_KINDS};
use rapier3d_f64::dynamics::IntegrationParameters;
use std::collections::BTreeMap;

/// A kind of rod: shape, material, fixed.
type Kind = (RodShape, MaterialId, bool);

impl DemPipeline {
    /// The kinds of rod (shape, material, fixed) the step is judged on, and how many rods of
    /// each. Up to [`MAX_TIMED_KINDS`] distinct kinds are taken as they are. A polydisperse
    /// set with more (radii or lengths drawn from a range) is represented, per material and
    /// fixedness, by the four corners of its (radius, length) box: every contact time of
    /// [`pattern_laws`] is a product of powers of the masses, radii and lengths, each
    /// monotonic in r and in L, so its extremes over the box are at corners, and timing the
    /// corners against each other bounds every pair without visiting all pairs of kinds.
    fn rod_kinds(&self) -> (Vec<Kind>, Vec<usize>) {
        type Key = (u64, u64, MaterialId, bool);
        let mut exact: BTreeMap<Key, usize> = BTreeMap::new();
        for rod in self.rods.iter().filter(|r| !r.removed) {
            let (r, l) = (rod.shape.radius.to_bits(), rod.shape.length.to_bits());
            *exact.entry((r, l, rod.material, rod.fixed)).or_default() += 1;
        }
        for &(shape, material) in &self.expected_rods {
            let (r, l) = (shape.radius.to_bits(), shape.length.to_bits());
            // as if two were present, so the kind meets itself
            *exact.entry((r, l, material, false)).or_default() += 2;
        }
        let kind = |&(r, l, m, f): &Key| {
            let shape = RodShape {
                radius: f64::from_bits(r),
                length: f64::from_bits(l),
            };
            (shape, m, f)
        };
        if exact.len() <= MAX_TIMED_KINDS {
            return exact.iter().map(|(k, n)| (kind(k), *n)).unzip();
        }
        // (material, fixed) -> (r min, r max, L min, L max), and the rods in it
        let mut boxes: BTreeMap<(MaterialId, bool), [f64; 4]> = BTreeMap::new();
        let mut totals: BTreeMap<(MaterialId, bool), usize> = BTreeMap::new();
        for (&(r, l, m, f), n) in &exact {
            let (r, l) = (f64::from_bits(r), f64::from_bits(l));
            let b = boxes
                .entry((m, f))
                .or_insert([f64::INFINITY, 0.0, f64::INFINITY, 0.0]);
            *b = [b[0].min(r), b[1].max(r), b[2].min(l), b[3].max(l)];
            *totals.entry((m, f)).or_default() += n;
        }
        let mut out = (Vec::new(), Vec::new());
        for ((m, f), [r0, r1, l0, l1]) in boxes {
            for (radius, length) in [(r0, l0), (r0, l1), (r1, l0), (r1, l1)] {
                out.0.push((RodShape { radius, length }, m, f));
                // a corner meets itself when its group has two rods or more
                out.1.push(totals[&(m, f)]);
            }
        }
        out
    }

    /// Declares a kind of rod that will be added during the run (e.g. by a pour), so that
    /// the automatic step ([`DemPipeline::time_step_report`]) is judged with it as if two
    /// such rods were present.
    ///
    /// Errors: a radius that is not positive, a length that is negative or not finite, or a
    /// material not of this pipeline (the step would be judged on nothing real).
    pub fn expect_rods(&mut self, shape: RodShape, material: MaterialId) -> Result<(), DemError> {
        shape.validate("DemPipeline::expect_rods(shape)")?;
        self.check_material(material, "DemPipeline::expect_rods")?;
        self.expected_rods.push((shape, material));
        Ok(())
    }

    /// The laws between every pair of body kinds present and the step they call for, with
    /// Hertz durations at the pipeline's reference impact speed
    /// ([`DemPipeline::set_impact_speed`]).
    pub fn time_step_report(&self) -> TimeStepReport {
        self.time_step_report_at(self.impact_speed)
    }

    /// The same at the impact speed `impact_speed` (m/s).
    pub fn time_step_report_at(&self, impact_speed: f64) -> TimeStepReport {
        let (kinds, counts) = self.rod_kinds();
        let mut wall_materials: Vec<MaterialId> = self.walls.iter().map(|w| w.material).collect();
        wall_materials.sort();
        wall_materials.dedup();
        let settings = self.settings;
        let body = |shape: RodShape, mat: MaterialId, fixed: bool| {
            BodyKind::rod(shape, self.materials[mat].density, fixed)
        };
        let timing = |c| PairTiming {
            constants: c,
            line_law: settings.line_law,
            junctions: settings.junctions,
            impact_speed,
        };
        let mut pairs = Vec::new();
        for (i, &(s1, m1, fixed1)) in kinds.iter().enumerate() {
            if fixed1 {
                continue;
            }
            let rod = body(s1, m1, false);
            for &w in &wall_materials {
                pairs.push(PairLaws {
                    rod_material: m1,
                    rod_shape: s1,
                    other_material: w,
                    other_shape: None,
                    other_fixed: true,
                    patterns: pattern_laws(rod, None, &timing(self.pair_constants(m1, w))),
                });
            }
            for (j, &(s2, m2, fixed2)) in kinds.iter().enumerate() {
                // each unordered pair of free kinds once; a kind with itself only if two exist
                if (j < i && !fixed2) || (j == i && counts[i] < 2) {
                    continue;
                }
                pairs.push(PairLaws {
                    rod_material: m1,
                    rod_shape: s1,
                    other_material: m2,
                    other_shape: Some(s2),
                    other_fixed: fixed2,
                    patterns: pattern_laws(
                        rod,
                        Some(body(s2, m2, fixed2)),
                        &timing(self.pair_constants(m1, m2)),
                    ),
                });
            }
        }
        // NaN (an overflow inside a law) counts as the shortest: it must not be skipped
        let shortest = pairs
            .iter()
            .flat_map(|p| p.patterns.iter().map(PatternLaw::shortest_time))
            .fold(
                f64::INFINITY,
                |a, t| if t < a || t.is_nan() { t } else { a },
            );
        TimeStepReport {
            pairs,
            shortest_contact: shortest,
            time_step: shortest * DEFAULT_STEP_FRACTION,
            max_time_step: shortest * MAX_STEP_FRACTION,
            impact_speed,
        }
    }

    /// The reference impact speed (m/s) of the Hertz durations (default
    /// [`crate::timestep::DEFAULT_IMPACT_SPEED`]).
    pub fn impact_speed(&self) -> f64 {
        self.impact_speed
    }

    /// Sets the reference impact speed (m/s, positive, finite): the fastest approach the
    /// step must resolve.
    pub fn set_impact_speed(&mut self, v: f64) -> Result<(), DemError> {
        self.impact_speed = error::positive("DemPipeline::set_impact_speed(v)", v)?;
        Ok(())
    }

    /// Sets rapier's integration parameters for DEM stepping at `dt` (s): one substep (with
    /// forces held over the step that is plain symplectic Euler), no CCD, no speed cap, and a
    /// length unit and prediction distance at the rods' scale. Refused: a `dt` that is not a
    /// positive normal number, or one above the stability limit of the contacts the rods and
    /// walls inserted so far can make ([`TimeStepReport::max_time_step`]; insert the bodies
    /// first).
    pub fn configure(&self, params: &mut IntegrationParameters, dt: f64) -> Result<(), DemError> {
        const ARGUMENT: &str = "DemPipeline::configure(dt)";
        let limit = self.time_step_report().max_time_step;
        if dt == f64::INFINITY && limit == f64::INFINITY {
            // most likely `time_step_report().time_step` of a scene with nothing to touch
            return Err(DemError::invalid(
                ARGUMENT,
                dt,
                "no contact can happen yet, so the laws set no step (the report's step is \
                 infinite): insert the walls and rods first, declare the rods to come with \
                 DemPipeline::expect_rods, or give the step in seconds",
            ));
        }
        error::positive(ARGUMENT, dt)?;
        if (dt > limit || dt.is_nan() || limit.is_nan()) && !limit.is_infinite() {
            return Err(DemError::argument(
                ARGUMENT,
                dt,
                Problem::AboveStabilityLimit { limit },
            ));
        }
        self.apply_time_step(params, dt);
        Ok(())
    }

    /// [`DemPipeline::configure`] without its checks.
    pub(crate) fn apply_time_step(&self, params: &mut IntegrationParameters, dt: f64) {
        let unit = if self.smallest_radius.is_finite() {
            2.0 * self.smallest_radius
        } else {
            1.0
        };
        params.dt = dt;
        params.num_solver_iterations = 1;
        params.max_ccd_substeps = 0;
        params.length_unit = unit;
        params.normalized_prediction_distance = self.skin() / unit;
        params.normalized_max_linear_velocity = f64::MAX;
    }
}

impl TimeStepReport {
    /// The pair and pattern with the shortest duration, if any contact can happen.
    pub fn limiting(&self) -> Option<(&PairLaws, &PatternLaw)> {
        let mut best: Option<(&PairLaws, &PatternLaw)> = None;
        for p in &self.pairs {
            for law in &p.patterns {
                let t = law.shortest_time();
                if best.is_none_or(|(_, b)| t < b.shortest_time() || t.is_nan()) {
                    best = Some((p, law));
                }
            }
        }
        best
    }
}
