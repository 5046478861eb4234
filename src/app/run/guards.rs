//! Guards against runs that blow up or never end: a cap on the number of steps, a health
//! check at every sample (every value finite), overlaps against the radius, and the energy of
//! a scene without a source.
//!
//! **Thresholds and why.**
//! - `max_steps` (default 1e9): a billion steps is hours to days of one core even for a few
//!   rods (the brass chute runs about 0.2 M steps/s), so a run asking for more is almost
//!   always a unit mistake (a duration in ms written in s, a step of 1e-300 s). Raise it for a
//!   genuinely long run.
//! - `overlap_warning` (5% of the smaller radius) and `overlap_error` (20%): the paper's laws
//!   are small-strain contact mechanics; Hertz theory assumes the contact patch small against
//!   the radius (patch half-width `sqrt(R δ)` is 22% of R at δ = 5% R, 45% at 20%), and the
//!   rods' overlaps in the paper's chute stay below 2% of r (1.1% brass, 2.0% acrylic, at the
//!   strikes on the gate). Past 20% a rod is passing
//!   through the other body rather than bouncing off it.
//! - `energy_growth` (5%): in a scene without a source (no insertion, no moving wall) the
//!   energy `K + U + W` (kinetic, gravitational, elastic) can only fall; a rise above its
//!   lowest value by more than this fraction of the energy the scene can exchange (its
//!   initial kinetic and elastic energy plus the free rods' weight over the scene's height)
//!   means the integration is adding energy. The shipped chute scenes rise by at most 0.2% of
//!   that scale (numerical noise of the contact onsets), a blow-up by orders of magnitude.

use super::recorder::RodTable;
use super::RunError;
use crate::error::DemError;
use crate::pipeline::ContactOther;
use crate::world::{ContactModel, RodWorld};
use serde::{Deserialize, Serialize};

/// The guards' settings, as the scene key `guards` (every field optional).
///
/// ```json
/// "guards": { "max_steps": 1e10, "overlap_warning": 0.05, "overlap_error": 0.2, "energy_growth": 0.05 }
/// ```
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GuardSpec {
    /// Largest number of steps a run may take (default 1e9).
    #[serde(default = "default_max_steps")]
    pub max_steps: f64,
    /// Overlap, as a fraction of the smaller radius of the two bodies, above which the run
    /// warns (default 0.05).
    #[serde(default = "default_overlap_warning")]
    pub overlap_warning: f64,
    /// Overlap fraction above which the run stops with an error (default 0.2).
    #[serde(default = "default_overlap_error")]
    pub overlap_error: f64,
    /// Rise of the energy above its lowest value, as a fraction of the scene's energy scale,
    /// above which a scene without an energy source warns (default 0.05).
    #[serde(default = "default_energy_growth")]
    pub energy_growth: f64,
}

fn default_max_steps() -> f64 {
    1e9
}
fn default_overlap_warning() -> f64 {
    0.05
}
fn default_overlap_error() -> f64 {
    0.2
}
fn default_energy_growth() -> f64 {
    0.05
}

impl Default for GuardSpec {
    fn default() -> Self {
        GuardSpec {
            max_steps: default_max_steps(),
            overlap_warning: default_overlap_warning(),
            overlap_error: default_overlap_error(),
            energy_growth: default_energy_growth(),
        }
    }
}

impl GuardSpec {
    /// Checks the values: positive and finite, the warning at most the error.
    pub fn validate(&self) -> Result<(), DemError> {
        for (field, v) in [
            ("guards.max_steps", self.max_steps),
            ("guards.overlap_warning", self.overlap_warning),
            ("guards.overlap_error", self.overlap_error),
            ("guards.energy_growth", self.energy_growth),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(DemError::invalid(
                    field,
                    v,
                    "must be a positive finite number",
                ));
            }
        }
        if self.max_steps < 1.0 {
            return Err(DemError::invalid(
                "guards.max_steps",
                self.max_steps,
                "must be at least 1",
            ));
        }
        if self.overlap_warning > self.overlap_error {
            return Err(DemError::invalid(
                "guards.overlap_warning",
                self.overlap_warning,
                &format!(
                    "must not exceed guards.overlap_error = {}",
                    self.overlap_error
                ),
            ));
        }
        Ok(())
    }
}

/// Energy of the rods: kinetic, gravitational, elastic (J).
pub fn energy(world: &RodWorld) -> f64 {
    let elastic = if world.contact_model() == ContactModel::Paper {
        world.elastic_energy()
    } else {
        0.0
    };
    world.kinetic_energy() + world.potential_energy() + elastic
}

/// The first rod whose kinetic or gravitational energy is not finite (its values are: the
/// numbers overflow), and which; else the contacts' elastic energy.
fn non_finite_energy(world: &RodWorld) -> (usize, &'static str) {
    let g = world.physics.gravity;
    for (i, (h, _, _)) in world.dem.rods().enumerate() {
        if world.dem.is_removed(i) {
            continue;
        }
        let Some(rb) = world.physics.bodies.get(h.body) else {
            continue;
        };
        // |ω|² overflows no later than the rotational energy, whose inertia is below m L²
        let kinetic = rb.mass() * rb.linvel().length_squared() + rb.angvel().length_squared();
        if !kinetic.is_finite() {
            return (i, "kinetic energy");
        }
        if !(rb.mass() * g.dot(rb.translation())).is_finite() {
            return (i, "gravitational energy");
        }
    }
    let first = world.contacts().first().map_or(0, |c| c.rod1 as usize);
    (first, "contacts' elastic energy")
}

/// What the guards carry through a run (saved in checkpoints).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct GuardState {
    /// Energy at the start (J).
    pub energy_start: f64,
    /// Largest energy at a sample (J).
    pub energy_max: f64,
    /// Smallest energy at a sample (J).
    pub energy_min: f64,
    /// The scale of the energy check (J).
    pub energy_scale: f64,
    /// Largest rise above the lowest energy, as a fraction of the scale.
    pub energy_growth: f64,
    /// Largest overlap seen, as a fraction of the smaller radius.
    pub overlap_fraction: f64,
    /// Warnings raised so far.
    pub warnings: Vec<String>,
    overlap_warned: bool,
    energy_warned: bool,
}

impl GuardState {
    /// Whether the scene started with energy to scale the growth by (a pour into an empty
    /// box starts with none: its growth is then meaningless).
    pub fn has_energy_scale(&self) -> bool {
        self.energy_scale > f64::MIN_POSITIVE
    }

    /// The state at the start of a run: energy scale from the initial state.
    pub fn start(world: &RodWorld) -> Self {
        let e = energy(world);
        let speed = world.reference_impact_speed();
        let weight_over_height: f64 = world
            .dem
            .present_rods()
            .filter_map(|(h, _, _)| world.physics.bodies.get(h.body))
            .filter(|b| b.is_dynamic())
            .map(|b| b.mass() * speed.gravity * speed.fall_height)
            .sum();
        let scale = world.kinetic_energy() + world.elastic_energy() + weight_over_height;
        GuardState {
            energy_start: e,
            energy_max: e,
            energy_min: e,
            energy_scale: scale.max(f64::MIN_POSITIVE),
            energy_growth: 0.0,
            overlap_fraction: 0.0,
            warnings: Vec::new(),
            overlap_warned: false,
            energy_warned: false,
        }
    }
}

/// The guards of a run.
pub struct Guards {
    /// The thresholds.
    pub spec: GuardSpec,
    /// Whether energy may grow (an action adds energy).
    pub energy_source: bool,
    /// The carried state.
    pub state: GuardState,
}

fn body_name(rod: u32, other: ContactOther) -> String {
    match other {
        ContactOther::Rod(j) => format!("rod {rod} and rod {j}"),
        ContactOther::Wall(w, _) => format!("rod {rod} and wall {w}"),
    }
}

impl Guards {
    /// After every step: rapier's quarantine (a body it had to disable) and the overlaps.
    pub fn after_step(
        &mut self,
        world: &RodWorld,
        rods: &RodTable,
        step: u64,
    ) -> Result<(), RunError> {
        let time = world.time();
        if let Some(&body) = world.physics.quarantine().bodies().first() {
            let rod = world
                .dem
                .rods()
                .position(|(h, _, _)| h.body == body)
                .unwrap_or(usize::MAX);
            return Err(RunError::Diverged {
                step,
                time,
                rod,
                what: "state (rapier disabled its body)".to_string(),
                checkpoint: None,
            });
        }
        if world.contact_model() != ContactModel::Paper {
            return Ok(());
        }
        self.check_motion(world, rods, step)?;
        for c in world.contacts() {
            let r = rods.contact_radius(c.rod1, c.other);
            let fraction = c.forces.overlap / r;
            if fraction > self.state.overlap_fraction || fraction.is_nan() {
                self.state.overlap_fraction = fraction;
                let percent = 100.0 * fraction;
                if fraction > self.spec.overlap_error || fraction.is_nan() {
                    return Err(RunError::Overlap {
                        step,
                        time,
                        bodies: body_name(c.rod1, c.other),
                        overlap: c.forces.overlap,
                        percent,
                        limit_percent: 100.0 * self.spec.overlap_error,
                        checkpoint: None,
                    });
                }
                if fraction > self.spec.overlap_warning && !self.state.overlap_warned {
                    self.state.overlap_warned = true;
                    self.warn(format!(
                        "at step {step}, t = {time} s, {} overlap by {:.3e} m, {percent:.1}% of \
                         the radius (warning above {}%, error above {}%)",
                        body_name(c.rod1, c.other),
                        c.forces.overlap,
                        100.0 * self.spec.overlap_warning,
                        100.0 * self.spec.overlap_error
                    ));
                }
            }
        }
        Ok(())
    }

    /// The fastest point of every free rod (centre speed plus spin times its reach) moves
    /// less in one step than the overlap error fraction of its radius: otherwise a contact
    /// could go past that depth within one step, or the rod through a wall or a rod unseen.
    fn check_motion(
        &mut self,
        world: &RodWorld,
        rods: &RodTable,
        step: u64,
    ) -> Result<(), RunError> {
        let dt = world.time_step();
        for (i, (h, shape, _)) in world.dem.rods().enumerate() {
            if !rods.present[i] || rods.fixed[i] {
                continue;
            }
            let Some(rb) = world.physics.bodies.get(h.body) else {
                continue;
            };
            let reach = 0.5 * shape.length + shape.radius;
            let distance = (rb.linvel().length() + rb.angvel().length() * reach) * dt;
            let fraction = distance / shape.radius;
            if fraction > self.spec.overlap_error || fraction.is_nan() {
                return Err(RunError::TooFast {
                    step,
                    time: world.time(),
                    rod: i,
                    distance,
                    percent: 100.0 * fraction,
                    limit_percent: 100.0 * self.spec.overlap_error,
                    checkpoint: None,
                });
            }
        }
        Ok(())
    }

    /// At a sample: every rod's pose and velocity and every contact's forces finite, and the
    /// energy of a scene without a source not growing.
    pub fn check(&mut self, world: &RodWorld, rods: &RodTable, step: u64) -> Result<(), RunError> {
        let time = world.time();
        let diverged = |rod: usize, what: &str| RunError::Diverged {
            step,
            time,
            rod,
            what: what.to_string(),
            checkpoint: None,
        };
        for (i, (h, _, _)) in world.dem.rods().enumerate() {
            if !rods.present.get(i).copied().unwrap_or(true) {
                continue;
            }
            let Some(rb) = world.physics.bodies.get(h.body) else {
                continue;
            };
            if !rb.is_enabled() {
                return Err(diverged(i, "state (rapier disabled its body)"));
            }
            let q = rb.rotation();
            for (what, ok) in [
                ("position", rb.translation().is_finite()),
                ("orientation", q.is_finite()),
                ("velocity", rb.linvel().is_finite()),
                ("angular velocity", rb.angvel().is_finite()),
            ] {
                if !ok {
                    return Err(diverged(i, what));
                }
            }
        }
        for c in world.contacts() {
            let f = &c.forces;
            if !(f.force.is_finite()
                && f.torque1.is_finite()
                && f.torque2.is_finite()
                && f.overlap.is_finite())
            {
                return Err(diverged(c.rod1 as usize, "contact force"));
            }
        }
        let e = energy(world);
        if !e.is_finite() {
            let (rod, what) = non_finite_energy(world);
            return Err(diverged(rod, what));
        }
        let s = &mut self.state;
        s.energy_max = s.energy_max.max(e);
        s.energy_min = s.energy_min.min(e);
        let growth = (e - s.energy_min) / s.energy_scale;
        s.energy_growth = s.energy_growth.max(growth);
        if !self.energy_source && growth > self.spec.energy_growth && !s.energy_warned {
            s.energy_warned = true;
            let message = format!(
                "at step {step}, t = {time} s, the energy rose to {e:.4e} J, {:.3e} J above its \
                 lowest value, {:.1}% of the scene's energy scale {:.3e} J (warning above \
                 {}%), with no energy source: the step may be too long for the contacts",
                e - s.energy_min,
                100.0 * growth,
                s.energy_scale,
                100.0 * self.spec.energy_growth
            );
            self.warn(message);
        }
        Ok(())
    }

    fn warn(&mut self, message: String) {
        eprintln!("warning: {message}");
        self.state.warnings.push(message);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::MaterialSet;
    use crate::rod::RodBuilder;
    use crate::wall::WallBuilder;
    use rapier3d_f64::math::Vector;

    /// A brass rod resting on an ABS floor, and a free one above it.
    fn world() -> RodWorld {
        let mut w = RodWorld::new(MaterialSet::paper());
        let (brass, abs) = (
            w.dem.materials().id("brass").unwrap(),
            w.dem.materials().id("abs").unwrap(),
        );
        w.insert_wall(WallBuilder::plane(Vector::ZERO, Vector::Z, abs))
            .unwrap();
        for z in [2e-3, 0.05] {
            let rod = RodBuilder::new(2e-3, 0.1, brass).translation(Vector::new(0.0, 0.0, z));
            w.insert_rod(rod).unwrap();
        }
        w.use_auto_time_step().unwrap();
        w
    }

    fn guards(w: &RodWorld, energy_source: bool) -> Guards {
        Guards {
            spec: GuardSpec::default(),
            energy_source,
            state: GuardState::start(w),
        }
    }

    #[test]
    fn a_non_finite_value_names_the_rod_the_step_and_the_time() {
        let mut w = world();
        for _ in 0..10 {
            w.step();
        }
        let rods = RodTable::of(&w);
        let mut g = guards(&w, false);
        g.check(&w, &rods, 10).unwrap();
        let body = w.dem.rods().nth(1).unwrap().0.body;
        w.physics.bodies[body].set_angvel(Vector::new(0.0, f64::NAN, 0.0), true);
        let e = g.check(&w, &rods, 10).unwrap_err();
        let text = e.to_string();
        assert!(
            matches!(
                e,
                RunError::Diverged {
                    rod: 1,
                    step: 10,
                    ..
                }
            ),
            "{text}"
        );
        assert!(text.contains("angular velocity") && text.contains(&format!("t = {}", w.time())));
        // a finite value whose energy overflows is named as such
        w.physics.bodies[body].set_angvel(Vector::ZERO, true);
        w.physics.bodies[body].set_linvel(Vector::new(1e160, 0.0, 0.0), true);
        let e = g.check(&w, &rods, 10).unwrap_err().to_string();
        assert!(e.contains("rod 1's kinetic energy"), "{e}");
    }

    #[test]
    fn energy_gained_without_a_source_is_a_warning_above_its_threshold() {
        let mut w = world();
        let rods = RodTable::of(&w);
        let mut quiet = guards(&w, false);
        let mut sourced = guards(&w, true);
        // the scale: no motion, no contact yet, the free rods' weight over the height of
        // the scene's reference fall
        let speed = w.reference_impact_speed();
        let mass: f64 = w
            .dem
            .rods()
            .map(|(h, _, _)| w.physics.bodies[h.body].mass())
            .sum();
        let scale = mass * speed.gravity * speed.fall_height;
        assert!((quiet.state.energy_scale - scale).abs() <= 1e-12 * scale);
        // give the upper rod 3%, then 6% of that scale as kinetic energy, at rest otherwise
        let body = w.dem.rods().nth(1).unwrap().0.body;
        let m = w.physics.bodies[body].mass();
        for (fraction, warned) in [(0.03, false), (0.06, true)] {
            let v = (2.0 * fraction * scale / m).sqrt();
            w.physics.bodies[body].set_linvel(Vector::new(v, 0.0, 0.0), true);
            quiet.check(&w, &rods, 1).unwrap();
            sourced.check(&w, &rods, 1).unwrap();
            assert!(
                (quiet.state.energy_growth - fraction).abs() < 1e-9,
                "{fraction}"
            );
            assert_eq!(quiet.state.warnings.len(), usize::from(warned));
            assert!(sourced.state.warnings.is_empty());
        }
        assert!(quiet.state.warnings[0].contains("no energy source"));
    }
}
