//! [`DemPipeline`]: reads rod poses from rapier's sets, finds the DEM's contacts, applies the
//! paper's contact forces to the bodies, and records every contact (unless told not to,
//! [`DemPipeline::set_contact_records`]). Call
//! [`DemPipeline::apply_forces`] before each `PhysicsPipeline::step`; with
//! [`CandidateSource::NarrowPhase`], also pass [`DemPipeline::hooks`] to that step (by
//! default the collision groups below keep rapier off the DEM's pairs, and the hooks change
//! nothing).
//!
//! **Where the pairs come from.** By default ([`CandidateSource::NeighborList`]) the DEM keeps
//! its own neighbour list ([`crate::neighbors`]) and rapier never sees a DEM pair: rods and
//! DEM walls are put in collision group [`DEM_GROUP`] with a filter that excludes it, so the
//! broad phase creates no pair between them (rods still meet every other collider of the app
//! through rapier's contacts, and rapier's queries still see them). The first-stage path,
//! [`CandidateSource::NarrowPhase`], takes the candidates from rapier's narrow phase instead,
//! which visits every candidate pair each step to ask the hooks; it is kept for comparison.

mod contacts;
mod proxies;
mod timing;

use crate::contact::geometry::RodAxis;
use crate::contact::{
    ContactEnd, ContactForces, ContactPattern, Junctions, LineLaw, PairConstants,
};
use crate::energy::{rod_energy, EnergyBalance, EnergyLedger};
use crate::error::{self, DemError};
use crate::hooks::{DemHooks, StockHooks};
use crate::material::{MaterialId, MaterialSet};
use crate::neighbors::feature_tree;
use crate::registry::{Entity, EntityKind, Registry};
use crate::rod::{RodBuilder, RodShape};
use crate::wall::{Feature, WallBuilder, WallGeometry, WallShape};
use rapier3d_f64::dynamics::{
    ImpulseJointSet, IntegrationParameters, IslandManager, MultibodyJointSet, RigidBodyHandle,
    RigidBodySet, SoftBodySet,
};
use rapier3d_f64::geometry::{ColliderHandle, ColliderSet, Group, InteractionGroups, NarrowPhase};

use rapier3d_f64::math::{Pose, Vector};
use rapier3d_f64::parry::partitioning::Bvh;
use rapier3d_f64::pipeline::PhysicsHooks;

/// The collision group of DEM colliders (rods and DEM walls) under the neighbour list: their
/// filter excludes it, so rapier makes no pair of two DEM colliders; every other collider
/// (whose filter includes all groups by default) still meets them.
pub const DEM_GROUP: Group = Group::GROUP_32;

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
    /// The wall's body: the fixed body [`DemPipeline::insert_wall`] made, or the parent of a
    /// registered collider (`None` for a collider without a parent).
    pub body: Option<RigidBodyHandle>,
    /// The collider.
    pub collider: ColliderHandle,
    /// Index of the wall in registration order.
    pub index: usize,
}

/// Where the DEM's candidate pairs come from.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum CandidateSource {
    /// The DEM's own Verlet list with a skin; rapier makes no DEM pair (the default).
    #[default]
    NeighborList,
    /// Rapier's narrow-phase pair list, every pair visited each step (the first stage's path).
    NarrowPhase,
}

/// Settings of the contact model.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemSettings {
    /// How line contacts turn eqs 4 / 13 into a force (default: the paper's fitted slope).
    #[serde(default)]
    pub line_law: LineLaw,
    /// Whether the normal force may pull at the end of a contact (default: no).
    #[serde(default)]
    pub contact_end: ContactEnd,
    /// How the point patterns meet (default: blended, see [`Junctions`]).
    #[serde(default)]
    pub junctions: Junctions,
    /// Where candidate pairs come from (default: the neighbour list).
    #[serde(default)]
    pub candidates: CandidateSource,
    /// Skin of the neighbour list, or the broad-phase margin of the narrow-phase path (m):
    /// pairs are listed this far ahead of contact. Default: a quarter of the smallest rod
    /// radius, set when the first rod is inserted.
    #[serde(default, alias = "margin")]
    pub skin: Option<f64>,
    /// Listed pairs (rod-rod, or rod-wall) from which the contact stage evaluates them on
    /// rayon's thread pool, with the crate's feature `parallel`; ignored without it. The
    /// forces are the same bits for any thread count: each pair's law runs on its own state,
    /// and the forces are added onto the rods in the list's order. Default
    /// [`DEFAULT_PARALLEL_PAIRS`].
    #[serde(default = "default_parallel_pairs")]
    pub parallel_pairs: usize,
}

/// Default of [`DemSettings::parallel_pairs`]: below this many pairs a step's contacts take
/// less time than waking the pool costs (measured on 2 cores, see the README's Performance).
pub const DEFAULT_PARALLEL_PAIRS: usize = 4096;

fn default_parallel_pairs() -> usize {
    DEFAULT_PARALLEL_PAIRS
}

impl DemSettings {
    /// Checks the values: a skin, if given, positive and finite; a fitted line law's load
    /// range positive and finite.
    pub fn check(&self) -> Result<(), DemError> {
        if let Some(skin) = self.skin {
            error::positive("DemSettings.skin", skin)?;
        }
        if let LineLaw::Fitted { max_line_load } = self.line_law {
            error::positive("DemSettings.line_law.max_line_load", max_line_load)?;
        }
        Ok(())
    }
}

impl Default for DemSettings {
    fn default() -> Self {
        DemSettings {
            line_law: LineLaw::default(),
            contact_end: ContactEnd::NonTensile,
            junctions: Junctions::default(),
            candidates: CandidateSource::default(),
            skin: None,
            parallel_pairs: DEFAULT_PARALLEL_PAIRS,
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
    /// Second body (`None`: a wall collider without a parent body).
    pub body2: Option<RigidBodyHandle>,
    /// The rod's index.
    pub rod1: u32,
    /// The other body: a rod's index, or a wall's index and feature.
    pub other: ContactOther,
    /// Steps the contact has lasted before this one.
    pub age: u32,
    /// The contact's pattern, normal, overlap, forces.
    pub forces: ContactForces,
}

/// The second body of a contact.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ContactOther {
    /// A rod, by index.
    Rod(u32),
    /// A wall, by index, and the feature touched.
    Wall(u32, Feature),
}

impl ContactRecord {
    /// The pattern.
    pub fn pattern(&self) -> ContactPattern {
        self.forces.pattern
    }
}

#[derive(Clone, Copy, Debug)]
pub(crate) struct RodEntry {
    pub handle: RodHandle,
    pub shape: RodShape,
    pub material: MaterialId,
    /// Inserted fixed ([`RodBuilder::fixed`]).
    pub fixed: bool,
    /// Taken out by [`DemPipeline::remove_rod`]; the entry stays so that indices are stable.
    pub removed: bool,
}

#[derive(Clone, Debug)]
pub(crate) struct WallEntry {
    pub handle: WallHandle,
    pub material: MaterialId,
    /// The shape it was made from (for snapshots).
    pub shape: WallShape,
    pub geometry: WallGeometry,
    pub tree: Option<Bvh>,
    /// The collider's pose at the last list build.
    pub built_pose: Pose,
    /// The features in world coordinates, and the pose they were moved by.
    pub world: WallGeometry,
    pub world_pose: Option<Pose>,
    /// Largest distance of a point of the wall from its frame's origin (m; 0: unbounded).
    pub radius: f64,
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
/// dem.configure(&mut params, 1e-6)?;
/// loop {
///     dem.apply_forces(&params, &mut bodies, &mut colliders, &narrow_phase);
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
    walls: Vec<WallEntry>,
    stage: contacts::ContactStage,
    smallest_radius: f64,
    stock_groups: bool,
    impact_speed: f64,
    removed: usize,
    ledger: EnergyLedger,
    /// Kinds of rod (shape, material) that will be added during the run (a pour): the
    /// automatic step is judged with them too.
    expected_rods: Vec<(RodShape, MaterialId)>,
}

impl DemPipeline {
    /// A pipeline for these materials, with default settings.
    pub fn new(materials: MaterialSet) -> Self {
        Self::unchecked(materials, DemSettings::default())
    }

    /// A pipeline with explicit settings, checked ([`DemSettings::check`]).
    pub fn with_settings(materials: MaterialSet, settings: DemSettings) -> Result<Self, DemError> {
        settings.check()?;
        Ok(Self::unchecked(materials, settings))
    }

    fn unchecked(materials: MaterialSet, settings: DemSettings) -> Self {
        let constants = materials.constants_table(settings.contact_end);
        DemPipeline {
            materials,
            settings,
            constants,
            registry: Registry::default(),
            rods: Vec::new(),
            walls: Vec::new(),
            stage: contacts::ContactStage::default(),
            smallest_radius: f64::INFINITY,
            stock_groups: false,
            impact_speed: crate::timestep::DEFAULT_IMPACT_SPEED,
            removed: 0,
            ledger: EnergyLedger::default(),
            expected_rods: Vec::new(),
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

    /// Sets [`DemSettings::parallel_pairs`]: the listed pairs from which the contact stage
    /// runs on rayon's pool (feature `parallel`); the results do not change, only the time.
    pub fn set_parallel_pairs(&mut self, pairs: usize) {
        self.settings.parallel_pairs = pairs;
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

    /// Whether rod colliders are proxies (the neighbour list, not the stock comparison).
    fn uses_proxies(&self) -> bool {
        self.settings.candidates == CandidateSource::NeighborList && !self.stock_groups
    }

    /// The collision groups of DEM walls under the current candidate source.
    fn dem_groups(&self) -> InteractionGroups {
        if self.uses_proxies() {
            proxies::dem_groups()
        } else {
            InteractionGroups::all()
        }
    }

    /// Creates a rod's body and collider in the given sets and registers it.
    pub fn insert_rod(
        &mut self,
        rod: RodBuilder,
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
    ) -> Result<RodHandle, DemError> {
        rod.check()?;
        self.check_material(rod.material, "RodBuilder")?;
        let density = self.materials[rod.material].density;
        let body = bodies.insert(rod.body(density));
        let collider = if self.uses_proxies() {
            // a proxy until the rod nears one of the app's colliders (see `proxies`)
            colliders.insert(
                rod.collider()
                    .position(rod.pose)
                    .collision_groups(proxies::proxy_groups()),
            )
        } else {
            colliders.insert_with_parent(rod.collider(), body, bodies)
        };
        // the body's mass now, not at rapier's next step (apps read it before stepping)
        bodies[body].recompute_mass_properties_from_colliders(colliders);
        let rb = &bodies[body];
        if rb.is_dynamic() {
            let (translational, rotational, moment) = rod_energy(rb, (rod.linvel, rod.angvel), 0.0);
            self.ledger.insert(translational + rotational, moment);
        }
        let index = self.rods.len();
        let handle = RodHandle {
            body,
            collider,
            index,
        };
        self.registry.insert(Entity {
            collider,
            body: Some(body),
            material: rod.material,
            kind: EntityKind::Rod {
                shape: rod.shape,
                index: index as u32,
            },
        });
        self.rods.push(RodEntry {
            handle,
            shape: rod.shape,
            material: rod.material,
            fixed: rod.fixed,
            removed: false,
        });
        self.stage.add_rod(
            RodAxis {
                center: rod.pose.translation,
                axis: rod.pose.rotation * Vector::Z,
                half_length: 0.5 * rod.shape.length,
                radius: rod.shape.radius,
            },
            (rod.linvel, rod.angvel),
        );
        self.smallest_radius = self.smallest_radius.min(rod.shape.radius);
        self.stage.list.invalidate();
        Ok(handle)
    }

    /// Creates a wall's fixed body and collider and registers it.
    pub fn insert_wall(
        &mut self,
        wall: WallBuilder,
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
    ) -> Result<WallHandle, DemError> {
        wall.check()?;
        self.check_material(wall.material, "WallBuilder")?;
        let body = bodies.insert(wall.body());
        let collider = colliders.insert_with_parent(wall.collider(), body, bodies);
        self.register(collider, Some(body), wall.shape, wall.material, colliders)
    }

    /// Makes an existing half-space, cuboid or triangle-mesh (taken two-sided) collider a DEM wall of `material`: rods then
    /// touch it with the paper's laws. The collider may have no parent (rapier's usual
    /// ground) or a fixed or kinematic parent; a kinematic wall's velocity enters friction.
    /// Under the neighbour list the collider's collision groups are set to [`DEM_GROUP`]
    /// (memberships) and every other group (filter), so that rapier makes no pair of it and a
    /// rod; it keeps meeting the app's other colliders.
    pub fn register_wall(
        &mut self,
        collider: ColliderHandle,
        bodies: &RigidBodySet,
        colliders: &mut ColliderSet,
        material: MaterialId,
    ) -> Result<WallHandle, DemError> {
        let what = format!("walls[{}]", self.walls.len());
        self.check_material(material, &what)?;
        let co = colliders.get(collider).ok_or_else(|| {
            DemError::unknown(
                format!("{what}.collider"),
                format!("{collider:?}"),
                "no such collider",
            )
        })?;
        let shape = WallShape::of_collider(co).ok_or_else(|| {
            DemError::unknown(
                format!("{what}.collider"),
                format!("{collider:?}"),
                "a wall must be a half-space, a cuboid or a triangle mesh",
            )
        })?;
        let body = co.parent();
        if let Some(b) = body {
            if bodies.get(b).is_none_or(|b| b.is_dynamic()) {
                // The DEM treats walls as immovable and writes no reaction onto them.
                return Err(DemError::unknown(
                    format!("{what}.collider"),
                    format!("{collider:?}"),
                    "a wall's body must be fixed or kinematic",
                ));
            }
        }
        self.register(collider, body, shape, material, colliders)
    }

    fn register(
        &mut self,
        collider: ColliderHandle,
        body: Option<RigidBodyHandle>,
        shape: WallShape,
        material: MaterialId,
        colliders: &mut ColliderSet,
    ) -> Result<WallHandle, DemError> {
        let groups = self.dem_groups();
        let co = &mut colliders[collider];
        co.set_collision_groups(groups);
        let pose = *co.position();
        let index = self.walls.len();
        let handle = WallHandle {
            body,
            collider,
            index,
        };
        self.registry.insert(Entity {
            collider,
            body,
            material,
            kind: EntityKind::Wall {
                index: index as u32,
            },
        });
        let geometry = shape.geometry();
        self.walls.push(WallEntry {
            handle,
            material,
            shape,
            tree: feature_tree(&geometry),
            radius: geometry.radius(),
            geometry,
            built_pose: pose,
            world: WallGeometry::default(),
            world_pose: None,
        });
        self.stage.list.invalidate();
        Ok(handle)
    }

    /// Removes a rod: its body and collider leave rapier's sets, the DEM forgets its
    /// collider, drops it from the last step's contacts and rebuilds the neighbour list at the
    /// next step without it. The rod keeps its index (the other rods keep theirs) and stays in
    /// [`DemPipeline::rods`], marked by [`DemPipeline::is_removed`]. Refused for a handle
    /// that is not one of this pipeline's rods, or one already removed.
    #[allow(clippy::too_many_arguments)]
    pub fn remove_rod(
        &mut self,
        rod: RodHandle,
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
        islands: &mut IslandManager,
        impulse_joints: &mut ImpulseJointSet,
        multibody_joints: &mut MultibodyJointSet,
        soft_bodies: &mut SoftBodySet,
    ) -> Result<(), DemError> {
        let field = format!("rods[{}]", rod.index);
        match self.rods.get(rod.index) {
            Some(e) if e.handle == rod && !e.removed => {}
            Some(e) if e.handle == rod => {
                return Err(DemError::invalid(field, rod.index, "was already removed"))
            }
            _ => {
                return Err(DemError::invalid(
                    field,
                    format!("{rod:?}"),
                    "is not a rod of this pipeline",
                ))
            }
        }
        if let Some(rb) = bodies.get(rod.body).filter(|b| b.is_dynamic()) {
            let previous = self.previous_velocity(rod.index, rb);
            let (translational, rotational, moment) =
                rod_energy(rb, previous, self.ledger.time_step());
            self.ledger.remove(translational + rotational, moment);
        }
        bodies.remove(
            rod.body,
            islands,
            colliders,
            impulse_joints,
            multibody_joints,
            soft_bodies,
            true,
        );
        // A proxy collider has no parent (see `proxies`), so removing the body left it behind.
        if colliders.get(rod.collider).is_some() {
            colliders.remove(rod.collider, islands, bodies, soft_bodies, false);
        }
        self.registry.remove(rod.collider);
        self.rods[rod.index].removed = true;
        self.removed += 1;
        self.stage.remove_rod(rod.index);
        Ok(())
    }

    /// Whether `rod` is a rod of this pipeline that has not been removed. A handle is a value:
    /// another pipeline's handle equal to one of this pipeline's counts as this one's.
    pub fn holds_rod(&self, rod: RodHandle) -> bool {
        matches!(self.rods.get(rod.index), Some(e) if e.handle == rod && !e.removed)
    }

    /// Rod `index`'s entry (snapshots).
    pub(crate) fn rod_entry(&self, index: usize) -> &RodEntry {
        &self.rods[index]
    }

    /// Wall `index`'s entry (snapshots).
    pub(crate) fn wall_entry(&self, index: usize) -> &WallEntry {
        &self.walls[index]
    }

    /// The contact stage (snapshots: the neighbour list's states, the rods' velocity memory).
    pub(crate) fn stage(&self) -> &contacts::ContactStage {
        &self.stage
    }

    /// The same, to restore a snapshot.
    pub(crate) fn stage_mut(&mut self) -> &mut contacts::ContactStage {
        &mut self.stage
    }

    /// How many rods have been removed.
    pub fn removed_rods(&self) -> usize {
        self.removed
    }

    /// Whether rod `index` was removed (`false` for an index that is no rod).
    pub fn is_removed(&self, index: usize) -> bool {
        self.rods.get(index).is_some_and(|r| r.removed)
    }

    /// Whether rod `index` was inserted fixed ([`RodBuilder::fixed`]; `false` for an index that
    /// is no rod): all that is left to say of a removed rod, whose body is gone.
    pub fn inserted_fixed(&self, index: usize) -> bool {
        self.rods.get(index).is_some_and(|r| r.fixed)
    }

    /// The rods still in the world, in insertion order.
    pub fn present_rods(&self) -> impl Iterator<Item = (RodHandle, RodShape, MaterialId)> + '_ {
        self.rods
            .iter()
            .filter(|r| !r.removed)
            .map(|r| (r.handle, r.shape, r.material))
    }

    /// The rods, in insertion order, removed ones included (so that `rods().nth(i)` is rod
    /// `i`).
    pub fn rods(&self) -> impl ExactSizeIterator<Item = (RodHandle, RodShape, MaterialId)> + '_ {
        self.rods.iter().map(|r| (r.handle, r.shape, r.material))
    }

    /// Number of rods.
    pub fn rod_count(&self) -> usize {
        self.rods.len()
    }

    /// The walls, in registration order, with their materials.
    pub fn walls(&self) -> impl ExactSizeIterator<Item = (WallHandle, MaterialId)> + '_ {
        self.walls.iter().map(|w| (w.handle, w.material))
    }

    /// The contact features of wall `index`, in its collider's frame.
    pub fn wall_geometry(&self, index: usize) -> Option<&WallGeometry> {
        self.walls.get(index).map(|w| &w.geometry)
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

    /// Hooks that run the same rods on rapier's own contacts instead (see [`StockHooks`]);
    /// call [`DemPipeline::use_rapier_contacts`] first so that rapier sees the DEM's pairs.
    pub fn stock_hooks(&self) -> StockHooks<'_> {
        StockHooks {
            registry: &self.registry,
            materials: &self.materials,
        }
    }

    /// Gives every DEM collider rapier's default collision groups, with every rod's collider
    /// attached to its body, so that rapier's own contacts act between rods and walls (the
    /// stock-rapier comparison).
    pub fn use_rapier_contacts(&mut self, bodies: &mut RigidBodySet, colliders: &mut ColliderSet) {
        self.stock_groups = true;
        for rod in &self.rods {
            colliders.set_parent(rod.handle.collider, Some(rod.handle.body), bodies);
        }
        for c in self
            .rods
            .iter()
            .map(|r| r.handle.collider)
            .chain(self.walls.iter().map(|w| w.handle.collider))
        {
            if let Some(co) = colliders.get_mut(c) {
                co.set_collision_groups(InteractionGroups::all());
            }
        }
    }

    /// Whether rod `index`'s collider is attached to its body (near one of the app's
    /// colliders, or always outside the neighbour list), rather than a proxy.
    pub fn is_collider_attached(&self, index: usize) -> bool {
        !self.uses_proxies() || self.stage.proxies.is_attached(index)
    }

    /// The rod whose collider is `collider` (a rod's collider has no parent body while it is
    /// a proxy: look the rod up here, e.g. after a ray cast).
    pub fn rod_of_collider(&self, collider: ColliderHandle) -> Option<RodHandle> {
        match self.registry.get(collider)?.kind {
            EntityKind::Rod { index, .. } => Some(self.rods[index as usize].handle),
            EntityKind::Wall { .. } => None,
        }
    }

    /// The skin of the neighbour list, or the broad-phase margin of the narrow-phase path (m).
    pub fn skin(&self) -> f64 {
        self.settings
            .skin
            .unwrap_or(if self.smallest_radius.is_finite() {
                0.25 * self.smallest_radius
            } else {
                1e-3
            })
    }

    /// Number of pairs (rod-rod and rod-wall feature) in the neighbour list.
    pub fn neighbor_pairs(&self) -> usize {
        self.stage.list.rod_pairs().len() + self.stage.list.wall_pairs().len()
    }

    /// How many times the neighbour list has been built.
    pub fn list_builds(&self) -> u64 {
        self.stage.list.builds()
    }

    /// The contacts found by the last [`DemPipeline::apply_forces`] (none if records are off,
    /// see [`DemPipeline::set_contact_records`]).
    pub fn contacts(&self) -> &[ContactRecord] {
        &self.stage.records
    }

    /// Whether [`DemPipeline::apply_forces`] keeps a record of every contact for
    /// [`DemPipeline::contacts`] (default: yes). An app that never reads them can turn them
    /// off: the step then writes no record (some 330 B a contact, a few percent of a dense
    /// bed's step, see the README's Performance). The forces, the energy ledger,
    /// [`DemPipeline::energy`] and [`DemPipeline::contact_elastic_energy`] stay the same to
    /// the last bit, with one exception: after [`DemPipeline::remove_rod`], until the next
    /// step, the stored energy of the removed rod's contacts stays in them (and so in the
    /// balance's friction and rolling terms, which count the springs' energy as not yet
    /// dissipated); with records it leaves with the rod.
    ///
    /// Everything that reads the contacts sees none: a [`RodWorld`](crate::RodWorld)'s
    /// `contacts`, the [`ImpactLog`](crate::ImpactLog), and the scene runner's guards,
    /// recorders and measurements (which is why the runner keeps them on). Takes effect at the
    /// next step (until then `energy` reads what the last step kept); not kept in a snapshot.
    pub fn set_contact_records(&mut self, keep: bool) {
        self.stage.skip_records = !keep;
    }

    /// The energy stored in the last step's contacts (J), from the records if that step kept
    /// them (so without a rod removed since), else as the step summed it.
    pub fn contact_elastic_energy(&self) -> f64 {
        self.stored_sums().elastic
    }

    /// The last step's stored energies: as the step summed them if it kept no records, else
    /// summed over the records (the same sums, without a rod removed since).
    fn stored_sums(&self) -> crate::energy::ContactSums {
        if self.stage.sums.stored {
            return self.stage.sums;
        }
        let mut sums = crate::energy::ContactSums::default();
        for c in &self.stage.records {
            sums.add_stored(&c.forces);
        }
        sums
    }

    /// Whether contacts are recorded ([`DemPipeline::set_contact_records`]).
    pub fn keeps_contact_records(&self) -> bool {
        !self.stage.skip_records
    }

    /// Computes every DEM contact from the bodies' current poses and velocities and writes the
    /// forces and torques onto the rods (resetting what the DEM wrote the step before).
    /// Candidates come from the neighbour list (rebuilt when the displacement bound says so)
    /// or from the narrow phase, as [`DemSettings::candidates`] says; nothing loops over all
    /// pairs.
    ///
    /// A rod's user force and torque belong to the DEM while it has or just had contacts: add
    /// forces of your own after this call, each step.
    pub fn apply_forces(
        &mut self,
        params: &IntegrationParameters,
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
        narrow_phase: &NarrowPhase,
    ) {
        let skin = self.skin();
        let source = self.settings.candidates;
        let proxies = self.uses_proxies();
        let ctx = contacts::StageContext {
            rods: &self.rods,
            walls: &mut self.walls,
            constants: &self.constants,
            materials: self.materials.len(),
            registry: &self.registry,
            settings: crate::contact::LawSettings {
                line_law: self.settings.line_law,
                junctions: self.settings.junctions,
                dt: params.dt,
            },
            parallel_pairs: self.settings.parallel_pairs,
        };
        self.stage
            .run(ctx, skin, source, proxies, bodies, colliders, narrow_phase);
        self.ledger.record_step(&self.stage.sums, params.dt);
    }

    /// The energy ledger: dissipation and wall work integrated over the steps.
    pub fn energy_ledger(&self) -> &EnergyLedger {
        &self.ledger
    }

    /// Replaces the energy ledger (a world loaded from a snapshot).
    pub(crate) fn set_energy_ledger(&mut self, ledger: EnergyLedger) {
        self.ledger = ledger;
    }

    /// The kinds of rod declared by [`DemPipeline::expect_rods`].
    pub fn expected_rods(&self) -> &[(RodShape, MaterialId)] {
        &self.expected_rods
    }

    /// The time of the positions the last [`DemPipeline::apply_forces`] computed its contacts
    /// at (s), counted from the first call.
    pub fn contact_time(&self) -> f64 {
        self.ledger.time()
    }

    /// The energy balance at the positions of the last [`DemPipeline::apply_forces`], in
    /// `gravity` (m/s²): call it after rapier's step (see [`crate::energy`] for the terms and
    /// why they close). Costs a pass over the rods and the last step's contacts.
    pub fn energy(&self, bodies: &RigidBodySet, gravity: Vector) -> EnergyBalance {
        let mut balance = EnergyBalance::default();
        let dt = self.ledger.time_step();
        for rod in self.rods.iter().filter(|r| !r.removed) {
            let Some(rb) = bodies.get(rod.handle.body).filter(|b| b.is_dynamic()) else {
                continue;
            };
            let previous = self.previous_velocity(rod.handle.index, rb);
            let (translational, rotational, moment) = rod_energy(rb, previous, dt);
            balance.translational += translational;
            balance.rotational += rotational;
            balance.gravitational -= gravity.dot(moment);
        }
        let stored = self.stored_sums();
        balance.tangential_elastic = stored.tangential_elastic;
        balance.rolling_elastic = stored.rolling_elastic;
        balance.normal_elastic = stored.normal_elastic;
        self.ledger.fill(&mut balance, gravity);
        balance
    }

    /// A rod's velocities before the last step, or its own before the first.
    fn previous_velocity(
        &self,
        index: usize,
        rb: &rapier3d_f64::dynamics::RigidBody,
    ) -> (Vector, Vector) {
        if self.ledger.steps() > 0 {
            self.stage.previous_velocity(index)
        } else {
            (rb.linvel(), rb.angvel())
        }
    }
}
