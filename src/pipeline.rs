//! [`DemPipeline`]: reads rod poses from rapier's sets, applies the paper's contact forces to
//! the bodies, and records every contact. Call [`DemPipeline::apply_forces`] before each
//! `PhysicsPipeline::step`, and pass [`DemPipeline::hooks`] to that step.

use crate::contact::geometry::RodAxis;
use crate::contact::law::{rod_rod_forces, rod_wall_forces};
use crate::contact::{
    ContactEnd, ContactForces, ContactPattern, Kinematics, LawSettings, LineLaw, PairConstants,
};
use crate::error::DemError;
use crate::hooks::{DemHooks, StockHooks};
use crate::material::{MaterialId, MaterialSet};
use crate::registry::{Entity, EntityKind, Registry};
use crate::rod::{RodBuilder, RodShape};
use crate::wall::{WallBuilder, WallShape};
use rapier3d_f64::dynamics::{IntegrationParameters, RigidBody, RigidBodyHandle, RigidBodySet};
use rapier3d_f64::geometry::{Collider, ColliderHandle, ColliderSet, NarrowPhase};
use rapier3d_f64::math::{Matrix, Vector};
use rapier3d_f64::pipeline::PhysicsHooks;

/// Handle of a rod: its body and collider.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct RodHandle {
    /// The rapier body.
    pub body: RigidBodyHandle,
    /// The capsule collider.
    pub collider: ColliderHandle,
    /// Index of the rod in insertion order.
    pub index: usize,
}

/// Handle of a wall.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct WallHandle {
    /// The fixed body (None if the wall was registered on an existing collider).
    pub body: Option<RigidBodyHandle>,
    /// The collider.
    pub collider: ColliderHandle,
}

/// Settings of the contact model.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DemSettings {
    /// How line contacts turn eqs 4 / 13 into a force (default: the paper's fitted slope).
    #[serde(default)]
    pub line_law: LineLaw,
    /// Whether the normal force may pull at the end of a contact (default: no).
    #[serde(default)]
    pub contact_end: ContactEnd,
    /// Distance (m) within which the broad phase reports a pair ahead of contact; a pair is
    /// never missed while no two bodies close faster than `margin / dt`. Default: a quarter
    /// of the smallest rod radius, set when the first rod is inserted.
    #[serde(default)]
    pub margin: Option<f64>,
}

impl Default for DemSettings {
    fn default() -> Self {
        DemSettings {
            line_law: LineLaw::default(),
            contact_end: ContactEnd::NonTensile,
            margin: None,
        }
    }
}

/// One active contact after a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactRecord {
    /// First collider (the rod).
    pub collider1: ColliderHandle,
    /// Second collider (a rod or a wall).
    pub collider2: ColliderHandle,
    /// First body.
    pub body1: RigidBodyHandle,
    /// Second body.
    pub body2: RigidBodyHandle,
    /// The contact's pattern, normal, overlap, forces.
    pub forces: ContactForces,
}

impl ContactRecord {
    /// The pattern.
    pub fn pattern(&self) -> ContactPattern {
        self.forces.pattern
    }
}

#[derive(Clone, Copy, Debug)]
struct RodEntry {
    handle: RodHandle,
    shape: RodShape,
    material: MaterialId,
}

/// The DEM stage of a rapier app.
///
/// ```no_run
/// # use rapier_rods::prelude::*;
/// # let (mut bodies, mut colliders) = (RigidBodySet::new(), ColliderSet::new());
/// # let mut params = IntegrationParameters::default();
/// # let (mut pipeline, mut islands, mut broad_phase, mut narrow_phase) = (PhysicsPipeline::new(), IslandManager::new(), DefaultBroadPhase::default(), NarrowPhase::new());
/// # let (mut ij, mut mj, mut sb, mut ccd) = (ImpulseJointSet::new(), MultibodyJointSet::new(), SoftBodySet::new(), CCDSolver::new());
/// let mut dem = DemPipeline::new(MaterialSet::paper());
/// let brass = dem.materials().id("brass").unwrap();
/// dem.insert_rod(RodBuilder::new(2e-3, 0.1, brass), &mut bodies, &mut colliders)?;
/// dem.configure(&mut params, 1e-6);
/// loop {
///     dem.apply_forces(&params, &mut bodies, &colliders, &narrow_phase);
///     pipeline.step(Vector::new(0.0, 0.0, -9.81), &params, &mut islands, &mut broad_phase,
///         &mut narrow_phase, &mut bodies, &mut colliders, &mut ij, &mut mj, &mut sb,
///         &mut ccd, &dem.hooks(), &());
/// }
/// # Ok::<(), rapier_rods::DemError>(())
/// ```
#[derive(Clone, Debug)]
pub struct DemPipeline {
    materials: MaterialSet,
    settings: DemSettings,
    constants: Vec<PairConstants>,
    registry: Registry,
    rods: Vec<RodEntry>,
    accumulated: Vec<(Vector, Vector)>,
    had_force: Vec<bool>,
    /// Each rod's velocities at the last call, for the centred velocities of the dashpots.
    previous_velocity: Vec<(Vector, Vector)>,
    /// Each rod's world axis in this step.
    axes: Vec<RodAxis>,
    contacts: Vec<ContactRecord>,
    smallest_radius: f64,
}

impl DemPipeline {
    /// A pipeline for these materials, with default settings.
    pub fn new(materials: MaterialSet) -> Self {
        Self::with_settings(materials, DemSettings::default())
    }

    /// A pipeline with explicit settings.
    pub fn with_settings(materials: MaterialSet, settings: DemSettings) -> Self {
        let constants = materials.constants_table(settings.contact_end);
        DemPipeline {
            materials,
            settings,
            constants,
            registry: Registry::default(),
            rods: Vec::new(),
            accumulated: Vec::new(),
            had_force: Vec::new(),
            previous_velocity: Vec::new(),
            axes: Vec::new(),
            contacts: Vec::new(),
            smallest_radius: f64::INFINITY,
        }
    }

    /// The materials and pair table.
    pub fn materials(&self) -> &MaterialSet {
        &self.materials
    }

    /// The settings.
    pub fn settings(&self) -> &DemSettings {
        &self.settings
    }

    /// The constants of the laws between two materials.
    pub fn pair_constants(&self, a: MaterialId, b: MaterialId) -> &PairConstants {
        &self.constants[a.0 * self.materials.len() + b.0]
    }

    fn check_material(&self, id: MaterialId, what: &str) -> Result<(), DemError> {
        if id.0 >= self.materials.len() {
            return Err(DemError::invalid(
                format!("{what}.material"),
                id.0,
                "is not a material of this pipeline",
            ));
        }
        Ok(())
    }

    /// Creates a rod's body and collider in the given sets and registers it.
    pub fn insert_rod(
        &mut self,
        rod: RodBuilder,
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
    ) -> Result<RodHandle, DemError> {
        let what = format!("rods[{}]", self.rods.len());
        rod.shape.validate(&what)?;
        self.check_material(rod.material, &what)?;
        let density = self.materials.get(rod.material).density;
        let body = bodies.insert(rod.body());
        let collider = colliders.insert_with_parent(rod.collider(density), body, bodies);
        let handle = RodHandle {
            body,
            collider,
            index: self.rods.len(),
        };
        self.registry.insert(Entity {
            collider,
            body,
            material: rod.material,
            kind: EntityKind::Rod {
                shape: rod.shape,
                index: self.rods.len() as u32,
            },
        });
        self.rods.push(RodEntry {
            handle,
            shape: rod.shape,
            material: rod.material,
        });
        self.accumulated.push((Vector::ZERO, Vector::ZERO));
        self.had_force.push(false);
        self.previous_velocity.push((rod.linvel, rod.angvel));
        self.axes.push(RodAxis {
            center: rod.pose.translation,
            axis: rod.pose.rotation * Vector::Z,
            half_length: 0.5 * rod.shape.length,
            radius: rod.shape.radius,
        });
        self.smallest_radius = self.smallest_radius.min(rod.shape.radius);
        Ok(handle)
    }

    /// Creates a wall's fixed body and collider and registers it.
    pub fn insert_wall(
        &mut self,
        wall: WallBuilder,
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
    ) -> Result<WallHandle, DemError> {
        wall.validate("wall")?;
        self.check_material(wall.material, "wall")?;
        let body = bodies.insert(wall.body());
        let collider = colliders.insert_with_parent(wall.collider(), body, bodies);
        self.registry.insert(Entity {
            collider,
            body,
            material: wall.material,
            kind: EntityKind::Wall { shape: wall.shape },
        });
        Ok(WallHandle {
            body: Some(body),
            collider,
        })
    }

    /// Makes an existing half-space or cuboid collider (attached to a fixed or kinematic body)
    /// a DEM wall of `material`: rods then touch it with the paper's laws.
    pub fn register_wall(
        &mut self,
        collider: ColliderHandle,
        bodies: &RigidBodySet,
        colliders: &ColliderSet,
        material: MaterialId,
    ) -> Result<WallHandle, DemError> {
        self.check_material(material, "wall")?;
        let co = colliders.get(collider).ok_or_else(|| {
            DemError::unknown("wall.collider", format!("{collider:?}"), "no such collider")
        })?;
        let shape = WallShape::of_collider(co).ok_or_else(|| {
            DemError::unknown(
                "wall.collider",
                format!("{collider:?}"),
                "a wall must be a half-space or a cuboid",
            )
        })?;
        let body = co.parent().ok_or_else(|| {
            DemError::unknown(
                "wall.collider",
                format!("{collider:?}"),
                "a wall needs a parent body",
            )
        })?;
        if bodies.get(body).is_none_or(|b| b.is_dynamic()) {
            // The DEM treats walls as immovable and writes no reaction onto them.
            return Err(DemError::unknown(
                "wall.collider",
                format!("{collider:?}"),
                "a wall's body must be fixed or kinematic",
            ));
        }
        self.registry.insert(Entity {
            collider,
            body,
            material,
            kind: EntityKind::Wall { shape },
        });
        Ok(WallHandle {
            body: None,
            collider,
        })
    }

    /// The rods, in insertion order.
    pub fn rods(&self) -> impl ExactSizeIterator<Item = (RodHandle, RodShape, MaterialId)> + '_ {
        self.rods.iter().map(|r| (r.handle, r.shape, r.material))
    }

    /// Number of rods.
    pub fn rod_count(&self) -> usize {
        self.rods.len()
    }

    /// The hooks to pass to `PhysicsPipeline::step`.
    pub fn hooks(&self) -> DemHooks<'_, ()> {
        DemHooks {
            registry: &self.registry,
            inner: &(),
        }
    }

    /// The hooks, forwarding every pair the DEM does not handle to your own `inner` hooks.
    pub fn hooks_with<'a, H: PhysicsHooks>(&'a self, inner: &'a H) -> DemHooks<'a, H> {
        DemHooks {
            registry: &self.registry,
            inner,
        }
    }

    /// Hooks that run the same rods on rapier's own contacts instead (see [`StockHooks`]).
    pub fn stock_hooks(&self) -> StockHooks<'_> {
        StockHooks {
            registry: &self.registry,
            materials: &self.materials,
        }
    }

    /// The broad-phase margin in force (m).
    pub fn margin(&self) -> f64 {
        self.settings
            .margin
            .unwrap_or(if self.smallest_radius.is_finite() {
                0.25 * self.smallest_radius
            } else {
                1e-3
            })
    }

    /// Sets rapier's integration parameters for DEM stepping at `dt` (s): one substep (with
    /// forces held over the step that is plain symplectic Euler), no CCD, no speed cap, and a
    /// length unit and prediction distance at the rods' scale so that the broad phase reports
    /// pairs [`DemPipeline::margin`] ahead of contact instead of at rapier's metre scale.
    pub fn configure(&self, params: &mut IntegrationParameters, dt: f64) {
        let unit = if self.smallest_radius.is_finite() {
            2.0 * self.smallest_radius
        } else {
            1.0
        };
        params.dt = dt;
        params.num_solver_iterations = 1;
        params.max_ccd_substeps = 0;
        params.length_unit = unit;
        params.normalized_prediction_distance = self.margin() / unit;
        params.normalized_max_linear_velocity = f64::MAX;
    }

    /// The contacts found by the last [`DemPipeline::apply_forces`].
    pub fn contacts(&self) -> &[ContactRecord] {
        &self.contacts
    }

    /// Computes every DEM contact from the bodies' current poses and velocities and writes the
    /// forces and torques onto the rods (resetting what the DEM wrote the step before). The
    /// candidate pairs come from the narrow phase's pair list, which the broad phase keeps
    /// for every pair within the margin; nothing loops over all pairs.
    ///
    /// A rod's user force and torque belong to the DEM while it has or just had contacts: add
    /// forces of your own after this call, each step.
    pub fn apply_forces(
        &mut self,
        params: &IntegrationParameters,
        bodies: &mut RigidBodySet,
        colliders: &ColliderSet,
        narrow_phase: &NarrowPhase,
    ) {
        for acc in &mut self.accumulated {
            *acc = (Vector::ZERO, Vector::ZERO);
        }
        self.contacts.clear();
        let settings = LawSettings {
            line_law: self.settings.line_law,
            dt: params.dt,
        };
        let n_mat = self.materials.len();
        // Every rod's world axis, once per step rather than once per candidate pair.
        for (axis, rod) in self.axes.iter_mut().zip(&self.rods) {
            if let Some(c) = colliders.get(rod.handle.collider) {
                *axis = rod_axis(c, rod.shape);
            }
        }
        for pair in narrow_phase.contact_pairs() {
            let (Some(e1), Some(e2)) = (
                self.registry.get(pair.collider1),
                self.registry.get(pair.collider2),
            ) else {
                continue;
            };
            let (rod, other) = match (e1.kind, e2.kind) {
                (EntityKind::Rod { .. }, _) => (e1, e2),
                (_, EntityKind::Rod { .. }) => (e2, e1),
                _ => continue,
            };
            let EntityKind::Rod { index, .. } = rod.kind else {
                unreachable!()
            };
            let axis = self.axes[index as usize];
            // Cheap rejections first: most candidate pairs are within the margin but apart.
            let (axis2, plane) = match other.kind {
                EntityKind::Rod { index: j, .. } => {
                    let axis2 = self.axes[j as usize];
                    let reach = axis.half_length + axis.radius + axis2.half_length + axis2.radius;
                    if (axis.center - axis2.center).length_squared() >= reach * reach {
                        continue;
                    }
                    (Some(axis2), None)
                }
                EntityKind::Wall { shape: wall } => {
                    let Some(c_other) = colliders.get(other.collider) else {
                        continue;
                    };
                    let a = axis.point(-axis.half_length);
                    let b = axis.point(axis.half_length);
                    let (p, n) = wall.plane_for(c_other.position(), a, b);
                    if (a - p).dot(n).min((b - p).dot(n)) >= axis.radius {
                        continue;
                    }
                    (None, Some((p, n)))
                }
            };
            let (Some(b_rod), Some(b_other)) = (bodies.get(rod.body), bodies.get(other.body))
            else {
                continue;
            };
            if !b_rod.is_dynamic() && !b_other.is_dynamic() {
                continue;
            }
            let constants = &self.constants[rod.material.0 * n_mat + other.material.0];
            let k_rod = kinematics(b_rod, self.previous_velocity[index as usize]);
            let forces = match (other.kind, axis2, plane) {
                (EntityKind::Rod { index: j, .. }, Some(axis2), _) => {
                    let k2 = kinematics(b_other, self.previous_velocity[j as usize]);
                    rod_rod_forces(&axis, &k_rod, &axis2, &k2, constants, &settings)
                }
                (_, _, Some((p, n))) => {
                    let k2 = kinematics(b_other, (b_other.linvel(), b_other.angvel()));
                    rod_wall_forces(&axis, &k_rod, p, n, &k2, constants, &settings)
                }
                _ => None,
            };
            let Some(forces) = forces else { continue };
            let com1 = k_rod.com;
            let com2 = b_other.mass_properties().world_com;
            for part in forces.parts.iter().flatten() {
                let acc = &mut self.accumulated[index as usize];
                acc.0 += part.force;
                acc.1 += (part.point - com1).cross(part.force);
                if let EntityKind::Rod { index: j, .. } = other.kind {
                    let acc = &mut self.accumulated[j as usize];
                    acc.0 -= part.force;
                    acc.1 -= (part.point - com2).cross(part.force);
                }
            }
            self.contacts.push(ContactRecord {
                collider1: rod.collider,
                collider2: other.collider,
                body1: rod.body,
                body2: other.body,
                forces,
            });
        }
        for (rod, previous) in self.rods.iter().zip(self.previous_velocity.iter_mut()) {
            if let Some(rb) = bodies.get(rod.handle.body) {
                *previous = (rb.linvel(), rb.angvel());
            }
        }
        for (rod, (acc, had)) in self
            .rods
            .iter()
            .zip(self.accumulated.iter().zip(self.had_force.iter_mut()))
        {
            let has = acc.0 != Vector::ZERO || acc.1 != Vector::ZERO;
            if !has && !*had {
                continue;
            }
            *had = has;
            if let Some(rb) = bodies.get_mut(rod.handle.body) {
                rb.reset_forces(false);
                rb.reset_torques(false);
                rb.add_force(acc.0, false);
                rb.add_torque(acc.1, false);
            }
        }
    }
}

/// World axis segment of a rod collider (capsule along local z).
fn rod_axis(collider: &Collider, shape: RodShape) -> RodAxis {
    let pose = collider.position();
    RodAxis {
        center: pose.translation,
        axis: pose.rotation * Vector::Z,
        half_length: 0.5 * shape.length,
        radius: shape.radius,
    }
}

/// The law's view of a body: dynamic bodies with their inverse mass and inertia, all others
/// immovable but with their velocity (a kinematic wall moves). `previous` is the body's
/// velocity one step ago, for the velocities at the positions' time (see
/// [`Kinematics::linvel_now`]).
fn kinematics(rb: &RigidBody, previous: (Vector, Vector)) -> Kinematics {
    let mp = rb.mass_properties();
    let (v, w) = (rb.linvel(), rb.angvel());
    let linvel_now = 1.5 * v - 0.5 * previous.0;
    let angvel_now = 1.5 * w - 0.5 * previous.1;
    if rb.is_dynamic() {
        let i = mp.effective_world_inv_inertia;
        Kinematics {
            com: mp.world_com,
            linvel: v,
            angvel: w,
            linvel_now,
            angvel_now,
            inv_mass: 1.0 / rb.mass(),
            inv_inertia: Matrix::from_cols(
                Vector::new(i.m11, i.m12, i.m13),
                Vector::new(i.m12, i.m22, i.m23),
                Vector::new(i.m13, i.m23, i.m33),
            ),
        }
    } else {
        Kinematics {
            linvel: v,
            angvel: w,
            linvel_now,
            angvel_now,
            ..Kinematics::immovable(mp.world_com)
        }
    }
}
