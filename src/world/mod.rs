//! [`RodWorld`]: a convenience world that owns rapier's sets and a [`DemPipeline`], picks a
//! stable DEM time step from the stiffest contact in the scene, and advances simulated time.

mod checkpoint;
mod impact;

pub use checkpoint::{
    BodySnapshot, ExpectedRodSnapshot, RodContactSnapshot, RodSnapshot, SnapshotError,
    WallContactSnapshot, WallShapeSnapshot, WallSnapshot, WorldSnapshot, WORLD_SNAPSHOT_FORMAT,
    WORLD_SNAPSHOT_VERSION,
};
pub use impact::ImpactSpeed;

use crate::error::{self, DemError};
use crate::material::{MaterialId, MaterialSet};
use crate::pipeline::{ContactRecord, DemPipeline, DemSettings, RodHandle, WallHandle};
use crate::rod::{RodBuilder, RodShape};
use crate::timestep::PatternLaw;
use crate::wall::{WallBuilder, WallMotion};
use rapier3d_f64::dynamics::RigidBody;
use rapier3d_f64::math::Vector;
use rapier3d_f64::pipeline::PhysicsWorld;

/// The laws of the scene and the step they call for.
#[derive(Clone, Debug, PartialEq)]
pub struct TimeStepReport {
    /// Every pair of body kinds that can touch, with the laws of its patterns.
    pub pairs: Vec<PairLaws>,
    /// Shortest contact duration (s); infinite when no contact can happen yet (one rod and
    /// no wall, say: insert the walls first, or declare the rods to come with
    /// [`crate::DemPipeline::expect_rods`]).
    pub shortest_contact: f64,
    /// The step chosen: [`crate::timestep::DEFAULT_STEP_FRACTION`] of the shortest duration
    /// (s); infinite, like it, when no contact can happen.
    pub time_step: f64,
    /// The longest step accepted: [`crate::timestep::MAX_STEP_FRACTION`] of it (s).
    pub max_time_step: f64,
    /// The reference impact speed the Hertz durations were evaluated at (m/s).
    pub impact_speed: f64,
}

/// The laws between a kind of rod and a wall or another kind of rod.
#[derive(Clone, Debug, PartialEq)]
pub struct PairLaws {
    /// The rod's material.
    pub rod_material: MaterialId,
    /// The rod's shape.
    pub rod_shape: RodShape,
    /// The other body's material.
    pub other_material: MaterialId,
    /// The other rod's shape, `None` for a wall.
    pub other_shape: Option<RodShape>,
    /// Whether the other rod is fixed.
    pub other_fixed: bool,
    /// One law per pattern that can occur.
    pub patterns: Vec<PatternLaw>,
}

/// Which contacts act between rods and walls.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum ContactModel {
    /// The paper's compliant laws, through the DEM (the default).
    #[default]
    Paper,
    /// Rapier's own constraint contacts, with the pair table's friction and restitution, at
    /// rapier's usual step ([`STOCK_TIME_STEP`]) and substeps.
    Rapier,
}

/// The step of the stock-rapier comparison (s): rapier's default 1/60 s with its default four
/// substeps, at a length unit of one rod diameter.
pub const STOCK_TIME_STEP: f64 = 1.0 / 60.0;

/// Above this many distinct kinds of rod (shape, material, fixed), the step is judged on the
/// corners of each material's (radius, length) range (see [`RodWorld::time_step_report`]).
pub const MAX_TIMED_KINDS: usize = 64;

/// A rapier world with rods, walls and the DEM.
pub struct RodWorld {
    /// Rapier's state: bodies, colliders, broad and narrow phase, integration parameters.
    pub physics: PhysicsWorld,
    /// The DEM stage.
    pub dem: DemPipeline,
    /// The impact speed given by [`RodWorld::set_impact_speed`] (m/s).
    impact_speed: Option<f64>,
    /// The region given by [`RodWorld::set_region`] (m).
    region: Option<[Vector; 2]>,
    time: f64,
    steps: u64,
    primed: bool,
    model: ContactModel,
    /// The moving walls and their schedules.
    moving_walls: Vec<(WallHandle, WallMotion)>,
}

impl RodWorld {
    /// An empty world with gravity `(0, 0, -9.81)` m/s².
    pub fn new(materials: MaterialSet) -> Self {
        Self::from_pipeline(DemPipeline::new(materials))
    }

    /// An empty world with explicit DEM settings (checked, [`DemSettings::check`]).
    pub fn with_settings(materials: MaterialSet, settings: DemSettings) -> Result<Self, DemError> {
        Ok(Self::from_pipeline(DemPipeline::with_settings(
            materials, settings,
        )?))
    }

    fn from_pipeline(dem: DemPipeline) -> Self {
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::new(0.0, 0.0, -9.81);
        RodWorld {
            physics,
            dem,
            impact_speed: None,
            region: None,
            time: 0.0,
            steps: 0,
            primed: false,
            model: ContactModel::Paper,
            moving_walls: Vec::new(),
        }
    }

    /// Sets gravity (m/s², finite).
    pub fn set_gravity(&mut self, g: Vector) -> Result<(), DemError> {
        self.physics.gravity = error::finite_vector("RodWorld::set_gravity(g)", g)?;
        Ok(())
    }

    /// Sets the approach speed (m/s, positive, finite) at which Hertz contact durations are
    /// evaluated for the time step: the fastest impact the scene should resolve. Without
    /// it the step uses [`RodWorld::reference_impact_speed`]'s estimate.
    pub fn set_impact_speed(&mut self, v: f64) -> Result<(), DemError> {
        self.impact_speed = Some(error::positive("RodWorld::set_impact_speed(v)", v)?);
        Ok(())
    }

    /// Sets the region the rods are meant to move in (m, a box from `min` to `max`, finite,
    /// `min <= max`; it may be flat, e.g. a chute's surface): the free fall of the reference
    /// impact speed is taken over its height too ([`RodWorld::reference_impact_speed`]).
    pub fn set_region(&mut self, min: Vector, max: Vector) -> Result<(), DemError> {
        error::finite_vector("RodWorld::set_region(min)", min)?;
        error::finite_vector("RodWorld::set_region(max)", max)?;
        if !min.cmple(max).all() {
            return Err(DemError::invalid(
                "RodWorld::set_region(max)",
                format!("{max:?}"),
                &format!("must be >= min = {min:?} in every component"),
            ));
        }
        self.region = Some([min, max]);
        Ok(())
    }

    /// Adds a rod.
    pub fn insert_rod(&mut self, rod: RodBuilder) -> Result<RodHandle, DemError> {
        let p = &mut self.physics;
        self.primed = false;
        self.dem.insert_rod(rod, &mut p.bodies, &mut p.colliders)
    }

    /// Removes a rod (see [`DemPipeline::remove_rod`]): the other rods keep their indices.
    pub fn remove_rod(&mut self, rod: RodHandle) -> Result<(), DemError> {
        let p = &mut self.physics;
        self.dem.remove_rod(
            rod,
            &mut p.bodies,
            &mut p.colliders,
            &mut p.islands,
            &mut p.impulse_joints,
            &mut p.multibody_joints,
            &mut p.soft_bodies,
        )
    }

    /// Adds a wall; a moving one ([`WallBuilder::moving`]) follows its schedule from now on.
    pub fn insert_wall(&mut self, wall: WallBuilder) -> Result<WallHandle, DemError> {
        let p = &mut self.physics;
        self.primed = false;
        let motion = wall.motion.clone();
        let handle = self
            .dem
            .insert_wall(wall, &mut p.bodies, &mut p.colliders)?;
        if let Some(m) = motion {
            self.moving_walls.push((handle, m));
        }
        Ok(handle)
    }

    /// Gives a wall whose body is velocity-based kinematic (e.g. one registered with
    /// [`DemPipeline::register_wall`]) a schedule, replacing any it had. Refused for a wall of
    /// this world without such a body.
    pub fn set_wall_motion(
        &mut self,
        wall: WallHandle,
        motion: WallMotion,
    ) -> Result<(), DemError> {
        let field = format!("walls[{}].motion", wall.index);
        let ours = self.dem.walls().any(|(w, _)| w == wall);
        let kinematic = wall
            .body
            .and_then(|b| self.physics.bodies.get(b))
            .is_some_and(|b| {
                b.body_type() == rapier3d_f64::dynamics::RigidBodyType::KinematicVelocityBased
            });
        if !(ours && kinematic) {
            return Err(DemError::invalid(
                field,
                format!("{wall:?}"),
                "only a wall of this world on a velocity-based kinematic body can move",
            ));
        }
        self.moving_walls.retain(|(w, _)| *w != wall);
        self.moving_walls.push((wall, motion));
        Ok(())
    }

    /// The moving walls and their schedules.
    pub fn moving_walls(&self) -> &[(WallHandle, WallMotion)] {
        &self.moving_walls
    }

    /// Declares a kind of rod that will be added during the run (e.g. by a pour), so that
    /// the automatic step ([`RodWorld::time_step_report`]) is judged with it as if two such
    /// rods were present. Errors: see [`DemPipeline::expect_rods`].
    pub fn expect_rods(&mut self, shape: RodShape, material: MaterialId) -> Result<(), DemError> {
        self.dem.expect_rods(shape, material)
    }

    /// Sets every moving wall's velocities for the step from now (see [`WallMotion`]).
    fn move_walls(&mut self) {
        let (t, dt) = (self.time, self.physics.integration_parameters.dt);
        for (wall, motion) in &self.moving_walls {
            let Some(body) = wall.body.and_then(|b| self.physics.bodies.get_mut(b)) else {
                continue;
            };
            let (v, w) = motion.step_velocity(t, dt);
            if body.linvel() != v {
                body.set_linvel(v, true);
            }
            if body.angvel() != w {
                body.set_angvel(w, true);
            }
        }
    }

    /// The walls, in insertion order, with their materials.
    pub fn walls(&self) -> Vec<(WallHandle, MaterialId)> {
        self.dem.walls().collect()
    }

    /// The laws between every pair of body kinds present and the step they call for, at
    /// the reference impact speed ([`RodWorld::reference_impact_speed`]). Up to
    /// [`MAX_TIMED_KINDS`] kinds of rod are timed as they are, more by the corners of their
    /// (radius, length) ranges ([`DemPipeline::time_step_report`]).
    pub fn time_step_report(&self) -> TimeStepReport {
        self.dem
            .time_step_report_at(self.reference_impact_speed().speed)
    }

    /// Uses the automatic step of [`RodWorld::time_step_report`]; returns it (s). Refused
    /// when no contact can happen in the scene (nothing to take the step from), and when the
    /// step comes out as zero, subnormal, NaN or above the stability limit (sizes, moduli or
    /// speeds out of range: the error names the law that asked for it).
    pub fn use_auto_time_step(&mut self) -> Result<f64, DemError> {
        let speed = self.reference_impact_speed();
        let report = self.dem.time_step_report_at(speed.speed);
        let dt = report.time_step;
        if dt == f64::INFINITY {
            return Err(DemError::invalid(
                "time_step",
                "auto",
                "no contact can happen in this scene: give the step in seconds",
            ));
        }
        if !(dt.is_normal() && dt > 0.0 && dt <= report.max_time_step) {
            return Err(DemError::invalid(
                "time_step",
                "auto",
                &format!(
                    "the automatic step would be {} s: {}; check the scene's sizes, \
                     Young's moduli, densities, gravity and speeds",
                    impact::num(dt),
                    self.describe_limit(&report, &speed)
                ),
            ));
        }
        self.configure(dt, &speed);
        Ok(dt)
    }

    /// Uses the step `dt` (s); refused above [`crate::timestep::MAX_STEP_FRACTION`] of the
    /// shortest contact. Returns a warning if `dt` is longer than the automatic step.
    pub fn set_time_step(&mut self, dt: f64) -> Result<Option<String>, DemError> {
        let speed = self.reference_impact_speed();
        let report = self.dem.time_step_report_at(speed.speed);
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(DemError::invalid(
                "time_step",
                dt,
                "must be a positive number of seconds",
            ));
        }
        if !dt.is_normal() {
            return Err(DemError::invalid(
                "time_step",
                dt,
                "is subnormal (below 2.2e-308 s): too small to compute with",
            ));
        }
        if dt > report.max_time_step || dt.is_nan() || report.max_time_step.is_nan() {
            return Err(DemError::invalid(
                "time_step",
                dt,
                &format!(
                    "exceeds the stability limit {:.3e} s (1/5 of the shortest contact: {})",
                    report.max_time_step,
                    self.describe_limit(&report, &speed)
                ),
            ));
        }
        self.configure(dt, &speed);
        Ok((dt > report.time_step * 1.000001).then(|| {
            format!(
                "time step {dt:.3e} s is longer than the automatic {:.3e} s: rebounds may be off by more than 1%",
                report.time_step
            )
        }))
    }

    /// Sets the step without checks (the callers checked it), with the impact speed it was
    /// judged at.
    fn configure(&mut self, dt: f64, speed: &ImpactSpeed) {
        // a speed the checks accepted is positive and finite
        let _ = self.dem.set_impact_speed(speed.speed);
        self.dem
            .apply_time_step(&mut self.physics.integration_parameters, dt);
        self.primed = false;
    }

    /// Which law sets the step, for messages: the pattern, the bodies and its duration, and
    /// the impact speed if a Hertz law.
    fn describe_limit(&self, report: &TimeStepReport, speed: &ImpactSpeed) -> String {
        let Some((pair, law)) = report.limiting() else {
            return "no contact can happen".to_string();
        };
        let materials = self.dem.materials();
        let other = match (pair.other_shape, pair.other_fixed) {
            (None, _) => format!("a wall of {}", materials.name_of(pair.other_material)),
            (Some(s), fixed) => format!(
                "a{} rod of {} (r = {} m, L = {} m)",
                if fixed { " fixed" } else { "" },
                materials.name_of(pair.other_material),
                impact::num(s.radius),
                impact::num(s.length)
            ),
        };
        let mut text = format!(
            "the {} contact of a rod of {} (r = {} m, L = {} m) with {other} lasts {} s",
            law.pattern.name(),
            materials.name_of(pair.rod_material),
            impact::num(pair.rod_shape.radius),
            impact::num(pair.rod_shape.length),
            impact::num(law.shortest_time())
        );
        if law.pattern.is_hertz() {
            text.push_str(&format!(" at an impact speed of {}", speed.describe()));
        }
        text
    }

    /// Switches the world to rapier's own contacts ([`ContactModel::Rapier`]): rapier's default
    /// integration parameters at [`STOCK_TIME_STEP`], with the length unit set to the
    /// smallest rod diameter so that rapier's tolerances suit the rods.
    pub fn use_stock_contacts(&mut self) {
        let unit = self
            .dem
            .rods()
            .map(|(_, s, _)| 2.0 * s.radius)
            .fold(f64::INFINITY, f64::min);
        let mut params = rapier3d_f64::dynamics::IntegrationParameters {
            dt: STOCK_TIME_STEP,
            ..Default::default()
        };
        if unit.is_finite() {
            params.length_unit = unit;
        }
        self.physics.integration_parameters = params;
        let p = &mut self.physics;
        self.dem
            .use_rapier_contacts(&mut p.bodies, &mut p.colliders);
        self.model = ContactModel::Rapier;
        self.primed = true;
    }

    /// The contact model in use.
    pub fn contact_model(&self) -> ContactModel {
        self.model
    }

    /// The current step (s).
    pub fn time_step(&self) -> f64 {
        self.physics.integration_parameters.dt
    }

    /// One DEM step: contact forces, then rapier's step with the DEM hooks.
    pub fn step(&mut self) {
        if self.model == ContactModel::Rapier {
            self.move_walls();
            self.physics.step_with_events(&self.dem.stock_hooks(), &());
            self.time += self.physics.integration_parameters.dt;
            self.steps += 1;
            return;
        }
        if !self.primed {
            if self.physics.integration_parameters.num_solver_iterations != 1 {
                // Never configured: the automatic step, or rapier's own if there is none
                // (unchecked: call `use_auto_time_step` for the checked step).
                let speed = self.reference_impact_speed();
                let dt = self.dem.time_step_report_at(speed.speed).time_step;
                let dt = if dt.is_normal() { dt } else { self.time_step() };
                self.configure(dt, &speed);
            }
            // Fill the pair list before the first forces are needed: a step of zero length
            // applies the user changes and runs collision detection without moving anything.
            // (The collision pipeline alone would consume the new bodies' change flags before
            // the physics pipeline could put them into its islands.)
            let dt = self.physics.integration_parameters.dt;
            self.physics.integration_parameters.dt = 0.0;
            self.physics.step_with_events(&self.dem.hooks(), &());
            self.physics.integration_parameters.dt = dt;
            self.primed = true;
        }
        self.move_walls();
        let p = &mut self.physics;
        self.dem.apply_forces(
            &p.integration_parameters,
            &mut p.bodies,
            &mut p.colliders,
            &p.narrow_phase,
        );
        self.physics.step_with_events(&self.dem.hooks(), &());
        self.time += self.physics.integration_parameters.dt;
        self.steps += 1;
    }

    /// Advances by `duration` (s, finite and >= 0), in whole steps (the last one may end past
    /// it by less than a step); the steps taken.
    ///
    /// Errors: a duration that is negative, NaN or infinite (which would never end), naming it.
    pub fn advance(&mut self, duration: f64) -> Result<u64, DemError> {
        if !(duration >= 0.0 && duration.is_finite()) {
            return Err(DemError::argument(
                "RodWorld::advance(duration)",
                duration,
                error::Problem::Negative,
            ));
        }
        let (start, end) = (self.steps, self.time + duration);
        while self.time < end - 1e-9 * self.time_step() {
            self.step();
        }
        Ok(self.steps - start)
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The contacts of the last step.
    pub fn contacts(&self) -> &[ContactRecord] {
        self.dem.contacts()
    }

    /// A rod's body.
    ///
    /// Panics if the handle is not of this world's rods; [`RodWorld::get_rod_body`] returns
    /// `None` instead.
    pub fn rod_body(&self, rod: RodHandle) -> &RigidBody {
        &self.physics.bodies[rod.body]
    }

    /// A rod's body, `None` if the handle is not of a rod in this world or the rod was removed
    /// (see [`DemPipeline::holds_rod`]: another world's handle equal to one of this world's
    /// cannot be told from it).
    pub fn get_rod_body(&self, rod: RodHandle) -> Option<&RigidBody> {
        if self.dem.holds_rod(rod) {
            self.physics.bodies.get(rod.body)
        } else {
            None
        }
    }

    /// Kinetic energy of all rods (J).
    pub fn kinetic_energy(&self) -> f64 {
        self.dem
            .present_rods()
            .map(|(h, _, _)| self.physics.bodies[h.body].kinetic_energy())
            .sum()
    }

    /// Potential energy of the rods in gravity, relative to the origin (J).
    pub fn potential_energy(&self) -> f64 {
        self.dem
            .present_rods()
            .map(|(h, _, _)| {
                let rb = &self.physics.bodies[h.body];
                if rb.is_dynamic() {
                    -rb.mass() * self.physics.gravity.dot(rb.center_of_mass())
                } else {
                    0.0
                }
            })
            .sum()
    }

    /// The energy balance of the rods (see [`crate::energy`]): under the paper's laws at the
    /// positions of the last step's contacts ([`RodWorld::contact_time`]), every term with
    /// the dissipation integrated since the start; under rapier's contacts, only the kinetic
    /// and gravitational terms, at [`RodWorld::time`] (what rapier's contacts dissipate is
    /// the balance's drift).
    pub fn energy(&self) -> crate::energy::EnergyBalance {
        let mut balance = self.dem.energy(&self.physics.bodies, self.physics.gravity);
        if self.model == ContactModel::Rapier {
            balance.time = self.time;
        }
        balance
    }

    /// The time of the positions at which the last step's contacts were computed (s): one
    /// step before [`RodWorld::time`] under the paper's laws (the forces of a step come from
    /// the positions at its start), [`RodWorld::time`] under rapier's contacts.
    pub fn contact_time(&self) -> f64 {
        match self.model {
            ContactModel::Paper if self.steps > 0 => self.dem.contact_time(),
            _ => self.time,
        }
    }

    /// Elastic energy stored in the contacts of the last step (J).
    pub fn elastic_energy(&self) -> f64 {
        self.dem.contact_elastic_energy()
    }
}
