//! Saving a [`RodWorld`] and loading it back, so that a run continues exactly where it
//! stopped: [`RodWorld::save`] gives a [`WorldSnapshot`] (serde, any format that keeps `f64`
//! exactly, e.g. JSON with `serde_json`'s `float_roundtrip`), [`RodWorld::load`] makes the
//! world again.
//!
//! **What the next step depends on, and where the snapshot keeps it.**
//! - Rapier's bodies: pose, velocities, mass properties, type. The snapshot keeps each rod's
//!   shape, material, pose and velocities and makes the body again with [`RodBuilder`], so its
//!   mass properties are computed by the same code from the same numbers; the world-frame
//!   inertia and centre of mass are then recomputed from the pose by the same rapier function
//!   that updates them after every step. Rods never sleep, carry no joints and no rapier
//!   contacts act between DEM bodies, so rapier keeps no other state that enters their
//!   integration (no warm-start impulses, no sleep timers, no island order that matters: each
//!   body is integrated on its own). A zero-length first step after loading applies the
//!   changes without moving anything, as at the start of a run.
//! - The forces: the DEM writes them before every step; a rod whose force it wrote last step
//!   is reset and written again, so the snapshot keeps that flag.
//! - The dashpots' centred velocities use each rod's velocity one step back: kept.
//! - Every contact's state (tangential spring, rolling spring, age), keyed by pair (two rod
//!   indices, or a rod, a wall and a feature). The neighbour list is built afresh at the first
//!   step; a touching pair is always in it, and its pairs are sorted, so the forces are summed
//!   in the same order as in a list built at another step.
//! - Time, step count, gravity, the step and the reference impact speed it was judged at.
//!
//! Not kept: rapier's contact manifolds (so a world under [`ContactModel::Rapier`] is
//! refused), bodies, colliders and joints an app added to [`RodWorld::physics`] itself, and
//! which rod colliders were attached near such colliders (recomputed at the first step).
//!
//! **Version rule.** [`WORLD_SNAPSHOT_VERSION`] changes whenever a field is added, removed or
//! changes meaning; [`RodWorld::load`] reads its own version only and refuses any other with
//! [`SnapshotError::Version`].

use super::{ContactModel, RodWorld};
use crate::contact::ContactState;
use crate::energy::{EnergyLedger, LedgerSnapshot};
use crate::error::DemError;
use crate::material::{Material, MaterialId, MaterialSet, PairProperties};
use crate::neighbors::{RodPair, WallPair};
use crate::pipeline::DemSettings;
use crate::rod::{RodBuilder, RodShape};
use crate::wall::{
    Feature, MeshSides, MeshWall, MotionPhase, WallBuilder, WallMesh, WallMotion, WallShape,
};
use rapier3d_f64::dynamics::{RigidBody, RigidBodyType};
use rapier3d_f64::math::{Pose, Rotation, Vector};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The `format` field of every world snapshot.
pub const WORLD_SNAPSHOT_FORMAT: &str = "rapier-rods world";

/// The snapshot layout this build writes and reads (see the module doc's version rule).
pub const WORLD_SNAPSHOT_VERSION: u32 = 2;

/// Why a snapshot could not be taken or loaded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SnapshotError {
    /// Not a world snapshot at all.
    #[error("not a rapier-rods world snapshot: format = \"{found}\" (expected \"{WORLD_SNAPSHOT_FORMAT}\")")]
    Format {
        /// The `format` found.
        found: String,
    },
    /// A snapshot of another layout.
    #[error(
        "world snapshot version {found}: this rapier-rods reads version {WORLD_SNAPSHOT_VERSION} \
         only (load it with the rapier-rods that wrote it)"
    )]
    Version {
        /// The version found.
        found: u32,
    },
    /// A world under rapier's own contacts, whose solver state a snapshot does not hold.
    #[error(
        "a world under rapier's own contacts cannot be saved: rapier's solver keeps warm-start \
         impulses in its contact manifolds, which a snapshot does not hold (use the paper's \
         contacts)"
    )]
    StockContacts,
    /// An index or size that does not fit the rest of the snapshot.
    #[error("world snapshot: {what}: {reason}")]
    Inconsistent {
        /// Which entry.
        what: String,
        /// What is wrong.
        reason: String,
    },
    /// A value the world refuses (a material, a rod, a wall).
    #[error("world snapshot: {0}")]
    Invalid(#[from] DemError),
}

/// The state of a [`RodWorld`] (see the module doc).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldSnapshot {
    /// Always [`WORLD_SNAPSHOT_FORMAT`].
    pub format: String,
    /// [`WORLD_SNAPSHOT_VERSION`] of the build that wrote it.
    pub version: u32,
    /// The materials, in id order.
    pub materials: Vec<NamedMaterial>,
    /// The pairs set explicitly.
    pub pairs: Vec<PairEntry>,
    /// The properties of every other pair.
    pub default_pair: PairProperties,
    /// The DEM settings.
    pub settings: DemSettings,
    /// Gravity (m/s²).
    pub gravity: [f64; 3],
    /// The step (s), if one was set.
    pub time_step: Option<f64>,
    /// The impact speed the step was judged at (m/s).
    pub step_impact_speed: f64,
    /// The impact speed given by [`RodWorld::set_impact_speed`] (m/s).
    pub impact_speed: Option<f64>,
    /// The region given by [`RodWorld::set_region`] (m).
    pub region: Option<[[f64; 3]; 2]>,
    /// Simulated time (s).
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// The walls, in index order.
    pub walls: Vec<WallSnapshot>,
    /// The rods, in index order, removed ones included.
    pub rods: Vec<RodSnapshot>,
    /// The states of the rod-rod contacts (only those with a state).
    pub rod_contacts: Vec<RodContactSnapshot>,
    /// The states of the rod-wall contacts (only those with a state).
    pub wall_contacts: Vec<WallContactSnapshot>,
    /// The moving walls' schedules ([`RodWorld::moving_walls`]).
    pub moving_walls: Vec<MovingWallSnapshot>,
    /// The kinds of rod declared to come during the run ([`RodWorld::expect_rods`]).
    pub expected_rods: Vec<ExpectedRodSnapshot>,
    /// The energy ledger ([`crate::energy`]).
    pub energy_ledger: LedgerSnapshot,
}

/// A moving wall's schedule.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MovingWallSnapshot {
    /// The wall's index.
    pub wall: usize,
    /// Its phases: velocity (m/s), angular velocity (rad/s), start and end (s; an end of
    /// `null` is for ever).
    pub phases: Vec<PhaseSnapshot>,
}

/// One phase of a wall's schedule.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhaseSnapshot {
    /// Velocity of the wall's origin (m/s).
    pub linvel: [f64; 3],
    /// Angular velocity (rad/s).
    pub angvel: [f64; 3],
    /// Start (s).
    pub start: f64,
    /// End (s); `None`: for ever.
    pub end: Option<f64>,
}

/// A kind of rod expected during the run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExpectedRodSnapshot {
    /// Radius (m).
    pub radius: f64,
    /// Cylinder length (m).
    pub length: f64,
    /// Material id.
    pub material: usize,
}

/// A material and its name.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NamedMaterial {
    /// The name.
    pub name: String,
    /// The constants.
    pub material: Material,
}

/// The properties of one pair of materials, by id.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PairEntry {
    /// One material's id.
    pub a: usize,
    /// The other's.
    pub b: usize,
    /// Their properties.
    pub properties: PairProperties,
}

/// A rigid body's kind and motion.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySnapshot {
    /// `"fixed"`, `"kinematic_position"`, `"kinematic_velocity"` or `"dynamic"`.
    pub kind: BodyKindSnapshot,
    /// Position (m).
    pub position: [f64; 3],
    /// Rotation, quaternion `x, y, z, w`.
    pub rotation: [f64; 4],
    /// Linear velocity (m/s).
    pub linvel: [f64; 3],
    /// Angular velocity (rad/s).
    pub angvel: [f64; 3],
}

/// A rigid body's type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BodyKindSnapshot {
    /// Fixed.
    Fixed,
    /// Kinematic, moved by setting its next position.
    KinematicPosition,
    /// Kinematic, moved by its velocity.
    KinematicVelocity,
    /// Dynamic.
    Dynamic,
}

/// One rod.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RodSnapshot {
    /// Radius (m).
    pub radius: f64,
    /// Cylinder length (m).
    pub length: f64,
    /// Material id.
    pub material: usize,
    /// Inserted fixed.
    pub fixed: bool,
    /// Removed from the world (its index stays taken).
    pub removed: bool,
    /// The body (`None` for a removed rod).
    pub body: Option<BodySnapshot>,
    /// Linear and angular velocity one step back (the dashpots' centred velocities).
    pub previous_velocity: [[f64; 3]; 2],
    /// Whether the DEM wrote a force on it at the last step.
    pub had_force: bool,
}

/// One wall.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallSnapshot {
    /// The shape, in the collider's frame.
    pub shape: WallShapeSnapshot,
    /// The collider's pose: position (m).
    pub position: [f64; 3],
    /// The collider's pose: rotation, quaternion `x, y, z, w`.
    pub rotation: [f64; 4],
    /// Material id.
    pub material: usize,
    /// The wall's body (`None`: a collider without a parent).
    pub body: Option<BodySnapshot>,
}

/// A wall's shape.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum WallShapeSnapshot {
    /// A half-space with this outward unit normal.
    HalfSpace {
        /// The normal.
        normal: [f64; 3],
    },
    /// A box.
    Cuboid {
        /// Half extents (m).
        half_extents: [f64; 3],
    },
    /// A welded triangle mesh.
    Mesh {
        /// Vertices (m).
        vertices: Vec<[f64; 3]>,
        /// Triangles (vertex indices).
        triangles: Vec<[u32; 3]>,
        /// The weld tolerance (m).
        tolerance: f64,
        /// Both sides (`true`) or the front only.
        two_sided: bool,
    },
}

/// The state of a rod-rod contact.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RodContactSnapshot {
    /// The first rod (`i < j`).
    pub i: u32,
    /// The second rod.
    pub j: u32,
    /// The state.
    pub state: ContactState,
}

/// The state of a rod-wall contact.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallContactSnapshot {
    /// The rod.
    pub rod: u32,
    /// The wall.
    pub wall: u32,
    /// The feature: `"face"`, `"edge"` or `"vertex"`.
    pub feature: FeatureKind,
    /// The feature's index.
    pub feature_index: u32,
    /// The state.
    pub state: ContactState,
}

/// The kind of a wall feature.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FeatureKind {
    /// A face.
    Face,
    /// An edge.
    Edge,
    /// A vertex.
    Vertex,
}

impl WorldSnapshot {
    /// Checks the format and version (see the module doc's version rule).
    pub fn check_version(&self) -> Result<(), SnapshotError> {
        if self.format != WORLD_SNAPSHOT_FORMAT {
            return Err(SnapshotError::Format {
                found: self.format.clone(),
            });
        }
        if self.version != WORLD_SNAPSHOT_VERSION {
            return Err(SnapshotError::Version {
                found: self.version,
            });
        }
        Ok(())
    }
}

fn array(v: Vector) -> [f64; 3] {
    v.to_array()
}

fn vector(a: [f64; 3]) -> Vector {
    Vector::from_array(a)
}

fn quaternion(q: Rotation) -> [f64; 4] {
    [q.x, q.y, q.z, q.w]
}

fn rotation(q: [f64; 4]) -> Rotation {
    Rotation::from_xyzw(q[0], q[1], q[2], q[3])
}

fn pose(position: [f64; 3], rotation_xyzw: [f64; 4]) -> Pose {
    Pose::from_parts(vector(position), rotation(rotation_xyzw))
}

fn body_snapshot(rb: &RigidBody) -> BodySnapshot {
    BodySnapshot {
        kind: match rb.body_type() {
            RigidBodyType::Fixed => BodyKindSnapshot::Fixed,
            RigidBodyType::KinematicPositionBased => BodyKindSnapshot::KinematicPosition,
            RigidBodyType::KinematicVelocityBased => BodyKindSnapshot::KinematicVelocity,
            // rapier's soft-body frames are no DEM body; they move as dynamic ones
            RigidBodyType::Dynamic | RigidBodyType::SoftFrame => BodyKindSnapshot::Dynamic,
        },
        position: array(rb.translation()),
        rotation: quaternion(*rb.rotation()),
        linvel: array(rb.linvel()),
        angvel: array(rb.angvel()),
    }
}

fn body_type(kind: BodyKindSnapshot) -> RigidBodyType {
    match kind {
        BodyKindSnapshot::Fixed => RigidBodyType::Fixed,
        BodyKindSnapshot::KinematicPosition => RigidBodyType::KinematicPositionBased,
        BodyKindSnapshot::KinematicVelocity => RigidBodyType::KinematicVelocityBased,
        BodyKindSnapshot::Dynamic => RigidBodyType::Dynamic,
    }
}

fn shape_snapshot(shape: &WallShape) -> WallShapeSnapshot {
    match shape {
        WallShape::HalfSpace { normal } => WallShapeSnapshot::HalfSpace {
            normal: array(*normal),
        },
        WallShape::Cuboid { half_extents } => WallShapeSnapshot::Cuboid {
            half_extents: array(*half_extents),
        },
        WallShape::Mesh(m) => WallShapeSnapshot::Mesh {
            vertices: m.mesh().vertices().iter().map(|v| array(*v)).collect(),
            triangles: m.mesh().triangles().to_vec(),
            tolerance: m.mesh().tolerance(),
            two_sided: m.sides() == MeshSides::TwoSided,
        },
    }
}

fn wall_shape(shape: &WallShapeSnapshot, what: &str) -> Result<WallShape, SnapshotError> {
    Ok(match shape {
        WallShapeSnapshot::HalfSpace { normal } => WallShape::HalfSpace {
            normal: vector(*normal),
        },
        WallShapeSnapshot::Cuboid { half_extents } => WallShape::Cuboid {
            half_extents: vector(*half_extents),
        },
        WallShapeSnapshot::Mesh {
            vertices,
            triangles,
            tolerance,
            two_sided,
        } => {
            let count = vertices.len() as u64;
            if let Some(t) = triangles
                .iter()
                .position(|t| t.iter().any(|&k| u64::from(k) >= count))
            {
                return Err(SnapshotError::Inconsistent {
                    what: format!("{what}.triangles[{t}]"),
                    reason: format!("indices must be below the {count} vertices"),
                });
            }
            let mesh = WallMesh::from_welded(
                vertices.iter().map(|v| vector(*v)).collect(),
                triangles.clone(),
                *tolerance,
            );
            let sides = if *two_sided {
                MeshSides::TwoSided
            } else {
                MeshSides::OneSided
            };
            WallShape::Mesh(Arc::new(MeshWall::new(mesh, sides)?))
        }
    })
}

fn feature_snapshot(f: Feature) -> (FeatureKind, u32) {
    match f {
        Feature::Face(i) => (FeatureKind::Face, i),
        Feature::Edge(i) => (FeatureKind::Edge, i),
        Feature::Vertex(i) => (FeatureKind::Vertex, i),
    }
}

fn feature(kind: FeatureKind, i: u32) -> Feature {
    match kind {
        FeatureKind::Face => Feature::Face(i),
        FeatureKind::Edge => Feature::Edge(i),
        FeatureKind::Vertex => Feature::Vertex(i),
    }
}

impl RodWorld {
    /// Everything the next steps depend on (see the module doc). Refused under rapier's own
    /// contacts ([`SnapshotError::StockContacts`]).
    pub fn save(&self) -> Result<WorldSnapshot, SnapshotError> {
        if self.model == ContactModel::Rapier {
            return Err(SnapshotError::StockContacts);
        }
        let materials = self.dem.materials();
        let bodies = &self.physics.bodies;
        let stage = self.dem.stage();
        let walls = (0..self.dem.walls().len())
            .map(|k| {
                let entry = self.dem.wall_entry(k);
                let collider_pose = self
                    .physics
                    .colliders
                    .get(entry.handle.collider)
                    .map_or(entry.built_pose, |c| *c.position());
                WallSnapshot {
                    shape: shape_snapshot(&entry.shape),
                    position: array(collider_pose.translation),
                    rotation: quaternion(collider_pose.rotation),
                    material: entry.material.0,
                    body: entry
                        .handle
                        .body
                        .and_then(|b| bodies.get(b))
                        .map(body_snapshot),
                }
            })
            .collect();
        let rods = (0..self.dem.rod_count())
            .map(|i| {
                let entry = self.dem.rod_entry(i);
                let ((linvel, angvel), had_force) = stage.rod_memory(i);
                RodSnapshot {
                    radius: entry.shape.radius,
                    length: entry.shape.length,
                    material: entry.material.0,
                    fixed: entry.fixed,
                    removed: entry.removed,
                    body: if entry.removed {
                        None
                    } else {
                        bodies.get(entry.handle.body).map(body_snapshot)
                    },
                    previous_velocity: [array(linvel), array(angvel)],
                    had_force,
                }
            })
            .collect();
        let fresh = ContactState::default();
        let list = &stage.list;
        Ok(WorldSnapshot {
            format: WORLD_SNAPSHOT_FORMAT.to_string(),
            version: WORLD_SNAPSHOT_VERSION,
            materials: (0..materials.len())
                .map(|k| NamedMaterial {
                    name: materials.name_of(MaterialId(k)).to_string(),
                    material: materials[MaterialId(k)],
                })
                .collect(),
            pairs: materials
                .pairs()
                .into_iter()
                .map(|(a, b, properties)| PairEntry {
                    a: a.0,
                    b: b.0,
                    properties,
                })
                .collect(),
            default_pair: materials.default_pair(),
            settings: *self.dem.settings(),
            gravity: array(self.physics.gravity),
            time_step: (self.physics.integration_parameters.num_solver_iterations == 1)
                .then_some(self.physics.integration_parameters.dt),
            step_impact_speed: self.dem.impact_speed(),
            impact_speed: self.impact_speed,
            region: self.region.map(|[a, b]| [array(a), array(b)]),
            time: self.time,
            steps: self.steps,
            walls,
            rods,
            rod_contacts: list
                .rod_pairs()
                .iter()
                .filter(|p| p.state != fresh)
                .map(|p| RodContactSnapshot {
                    i: p.i,
                    j: p.j,
                    state: p.state,
                })
                .collect(),
            wall_contacts: list
                .wall_pairs()
                .iter()
                .filter(|p| p.state != fresh)
                .map(|p| {
                    let (kind, index) = feature_snapshot(p.feature);
                    WallContactSnapshot {
                        rod: p.rod,
                        wall: p.wall,
                        feature: kind,
                        feature_index: index,
                        state: p.state,
                    }
                })
                .collect(),
            moving_walls: self
                .moving_walls
                .iter()
                .map(|(w, m)| MovingWallSnapshot {
                    wall: w.index,
                    phases: m
                        .phases()
                        .iter()
                        .map(|p| PhaseSnapshot {
                            linvel: array(p.linvel),
                            angvel: array(p.angvel),
                            start: p.start,
                            end: p.end.is_finite().then_some(p.end),
                        })
                        .collect(),
                })
                .collect(),
            expected_rods: self
                .dem
                .expected_rods()
                .iter()
                .map(|(shape, m)| ExpectedRodSnapshot {
                    radius: shape.radius,
                    length: shape.length,
                    material: m.0,
                })
                .collect(),
            energy_ledger: self.dem.energy_ledger().snapshot(),
        })
    }

    /// The world of a snapshot, ready to step on as if it had never stopped. Refused: another
    /// format or version, and entries that do not fit together.
    pub fn load(snapshot: &WorldSnapshot) -> Result<RodWorld, SnapshotError> {
        snapshot.check_version()?;
        let mut materials = MaterialSet::new();
        for m in &snapshot.materials {
            materials.insert(&m.name, m.material)?;
        }
        let count = materials.len();
        let material = |id: usize, what: String| {
            if id < count {
                Ok(MaterialId(id))
            } else {
                Err(SnapshotError::Inconsistent {
                    what,
                    reason: format!("material {id} is not one of the {count} materials"),
                })
            }
        };
        for (k, p) in snapshot.pairs.iter().enumerate() {
            let a = material(p.a, format!("pairs[{k}].a"))?;
            let b = material(p.b, format!("pairs[{k}].b"))?;
            materials.set_pair(a, b, p.properties)?;
        }
        materials.set_default_pair(snapshot.default_pair)?;
        let mut world = RodWorld::with_settings(materials, snapshot.settings)?;
        world.set_gravity(vector(snapshot.gravity))?;
        if let Some(v) = snapshot.impact_speed {
            world.set_impact_speed(v)?;
        }
        if let Some([a, b]) = snapshot.region {
            world.set_region(vector(a), vector(b))?;
        }
        for (k, w) in snapshot.walls.iter().enumerate() {
            let what = format!("walls[{k}]");
            let shape = wall_shape(&w.shape, &what)?;
            let id = material(w.material, format!("{what}.material"))?;
            let handle =
                world.insert_wall(WallBuilder::with(shape, pose(w.position, w.rotation), id))?;
            if let (Some(b), Some(body)) = (handle.body, &w.body) {
                restore_body(&mut world.physics.bodies[b], body);
            }
        }
        for (i, r) in snapshot.rods.iter().enumerate() {
            let what = format!("rods[{i}]");
            let id = material(r.material, format!("{what}.material"))?;
            let mut rod = RodBuilder::new(r.radius, r.length, id).fixed(r.fixed);
            match (&r.body, r.removed) {
                (Some(b), false) => {
                    rod = rod
                        .translation(vector(b.position))
                        .rotation(rotation(b.rotation))
                        .linvel(vector(b.linvel))
                        .angvel(vector(b.angvel));
                }
                (None, true) => {}
                _ => {
                    return Err(SnapshotError::Inconsistent {
                        what,
                        reason: "a rod has a body exactly when it is not removed".to_string(),
                    })
                }
            }
            let handle = world.insert_rod(rod)?;
            if let Some(b) = &r.body {
                let rb = &mut world.physics.bodies[handle.body];
                if rb.body_type() != body_type(b.kind) {
                    restore_body(rb, b);
                }
            }
        }
        for (i, r) in snapshot.rods.iter().enumerate() {
            if r.removed {
                let handle = world.dem.rod_entry(i).handle;
                world.remove_rod(handle)?;
            }
            let [v, w] = r.previous_velocity;
            world
                .dem
                .stage_mut()
                .set_rod_memory(i, (vector(v), vector(w)), r.had_force);
        }
        world.restore_contacts(snapshot)?;
        for (k, m) in snapshot.moving_walls.iter().enumerate() {
            let what = format!("moving_walls[{k}]");
            if m.wall >= snapshot.walls.len() {
                return Err(SnapshotError::Inconsistent {
                    what,
                    reason: format!(
                        "wall {} is not one of the {} walls",
                        m.wall,
                        snapshot.walls.len()
                    ),
                });
            }
            let phases = m
                .phases
                .iter()
                .map(|p| MotionPhase {
                    linvel: vector(p.linvel),
                    angvel: vector(p.angvel),
                    start: p.start,
                    end: p.end.unwrap_or(f64::INFINITY),
                })
                .collect();
            let motion = WallMotion::new(phases, &what)?;
            let handle = world.dem.wall_entry(m.wall).handle;
            world.set_wall_motion(handle, motion)?;
        }
        for (k, e) in snapshot.expected_rods.iter().enumerate() {
            let id = material(e.material, format!("expected_rods[{k}].material"))?;
            let shape = RodShape {
                radius: e.radius,
                length: e.length,
            };
            // named by the snapshot's field, with the pipeline's reason
            world
                .expect_rods(shape, id)
                .map_err(|error| SnapshotError::Inconsistent {
                    what: format!("expected_rods[{k}]"),
                    reason: error.to_string(),
                })?;
        }
        world
            .dem
            .set_energy_ledger(EnergyLedger::from_snapshot(&snapshot.energy_ledger));
        if let Some(dt) = snapshot.time_step {
            world.dem.set_impact_speed(snapshot.step_impact_speed)?;
            world
                .dem
                .apply_time_step(&mut world.physics.integration_parameters, dt);
        }
        world.time = snapshot.time;
        world.steps = snapshot.steps;
        world.primed = false;
        Ok(world)
    }

    /// Puts the snapshot's contact states into the neighbour list (sorted, as it keeps
    /// them), to be carried into the pairs at the first rebuild.
    fn restore_contacts(&mut self, snapshot: &WorldSnapshot) -> Result<(), SnapshotError> {
        let (rods, walls) = (snapshot.rods.len() as u64, snapshot.walls.len() as u64);
        let mut rod_pairs = Vec::with_capacity(snapshot.rod_contacts.len());
        for (k, c) in snapshot.rod_contacts.iter().enumerate() {
            if !(c.i < c.j && u64::from(c.j) < rods) {
                return Err(SnapshotError::Inconsistent {
                    what: format!("rod_contacts[{k}]"),
                    reason: format!("needs i < j < {rods} (the rods)"),
                });
            }
            rod_pairs.push(RodPair {
                i: c.i,
                j: c.j,
                apart_while: 0.0,
                state: c.state,
            });
        }
        let mut wall_pairs = Vec::with_capacity(snapshot.wall_contacts.len());
        for (k, c) in snapshot.wall_contacts.iter().enumerate() {
            if !(u64::from(c.rod) < rods && u64::from(c.wall) < walls) {
                return Err(SnapshotError::Inconsistent {
                    what: format!("wall_contacts[{k}]"),
                    reason: format!("needs rod < {rods} and wall < {walls}"),
                });
            }
            wall_pairs.push(WallPair {
                rod: c.rod,
                wall: c.wall,
                feature: feature(c.feature, c.feature_index),
                inside_while: 0.0,
                state: c.state,
            });
        }
        rod_pairs.sort_by_key(|p| (p.i, p.j));
        wall_pairs.sort_by_key(|p| (p.rod, p.wall, p.feature));
        self.dem
            .stage_mut()
            .list
            .restore_states(rod_pairs, wall_pairs);
        Ok(())
    }
}

/// Sets a body's type, pose and velocities as saved.
fn restore_body(rb: &mut RigidBody, b: &BodySnapshot) {
    let kind = body_type(b.kind);
    if rb.body_type() != kind {
        rb.set_body_type(kind, true);
    }
    rb.set_position(pose(b.position, b.rotation), true);
    rb.set_linvel(vector(b.linvel), true);
    rb.set_angvel(vector(b.angvel), true);
}
