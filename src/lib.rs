//! # rapier-rods
//!
//! Discrete Element Method physics of rod-like particles (spherocylinders: a cylinder of length
//! L capped by two hemispheres of radius r) on the rapier physics engine, after M. Saeki and
//! R. Arai, *Inclined chute flow of rod-like particles using the discrete element method*.
//!
//! Rapier supplies the bodies, capsule colliders, broad phase and integrator (symplectic Euler,
//! quaternions, the gyroscopic term of Euler's equations, eq 2). This crate supplies the
//! paper's compliant contact laws, one per contact pattern, applied as external forces before
//! each step. Rapier's own constraint contacts stay off for the pairs the DEM handles while
//! the rest of the app keeps stock rapier: by default through collision groups (rods and DEM
//! walls are in [`DEM_GROUP`], which rapier's broad phase never pairs with itself), or, on the
//! first stage's path ([`CandidateSource::NarrowPhase`]), through [`DemHooks`], which must
//! then be passed to rapier's step.
//!
//! | pattern | law | equations |
//! |---|---|---|
//! | cylinder on wall | line contact, linear spring | 3-5 |
//! | cap on wall | Hertz | 8-9 |
//! | cap on cap | Hertz | 8, 10 |
//! | cap on cylinder | Hertz | 8, 11 |
//! | parallel cylinders | line contact, linear spring | 12-13, 5 |
//! | inclined cylinders | Hertz, elliptic | 8, 14-19 |
//!
//! The laws are pure functions in [`contact`]; [`DemPipeline`] is the edge that reads rapier's
//! poses and writes forces; [`RodWorld`] owns a whole world for the common case.
//!
//! ## In an existing rapier app
//! ```no_run
//! use rapier_rods::prelude::*;
//! let mut world = PhysicsWorld::new();
//! world.gravity = Vector::new(0.0, 0.0, -9.81); // rapier's default points along -y
//! let mut dem = DemPipeline::new(MaterialSet::paper());
//! let (brass, abs) = (dem.materials().id("brass").unwrap(), dem.materials().id("abs").unwrap());
//! dem.insert_wall(WallBuilder::plane(Vector::ZERO, Vector::Z, abs),
//!     &mut world.bodies, &mut world.colliders)?; // an ABS floor at z = 0
//! dem.insert_rod(RodBuilder::new(1.98e-3, 117.04e-3, brass)
//!     .translation(Vector::new(0.0, 0.0, 0.07)), &mut world.bodies, &mut world.colliders)?;
//! // the step the stiffest contact of the scene calls for (insert the walls and rods first)
//! let dt = dem.time_step_report().time_step;
//! dem.configure(&mut world.integration_parameters, dt)?;
//! for _ in 0..1000 {
//!     dem.apply_forces(&world.integration_parameters, &mut world.bodies,
//!         &mut world.colliders, &world.narrow_phase);
//!     world.step_with_events(&(), &());
//! }
//! # Ok::<(), rapier_rods::DemError>(())
//! ```
//! The README's snippet does the same with rapier's sets spelled out and checks that the rod
//! comes to rest; `examples/embed.rs` puts rods beside stock rapier bodies.
//!
//! ## Walls
//! Half-spaces, cuboids and triangle meshes ([`WallBuilder::plane`], [`WallBuilder::cuboid`],
//! [`WallBuilder::mesh`], [`WallBuilder::stl`]), each a set of faces, edges and vertices the
//! rods touch with the wall laws ([`wall`]); [`wall::shapes`] generates silos, hoppers and
//! drums.
//!
//! ## Choices the paper leaves open
//! Each is documented where it is made: effective mass and the tensile end in
//! [`contact::damping`], the tangential law (by default a Mindlin spring capped by Coulomb,
//! [`contact::tangential`]; the paper's eq 7 with its zero-slip rule in [`contact::friction`]),
//! rolling resistance about the rod's axis in [`contact::rolling`], the parallel/inclined
//! switch in [`contact::geometry::rod_rod`], line/cap on a wall in
//! [`contact::geometry::rod_wall`], the line-fit load range in [`contact::LineLaw`],
//! densities in [`Material`], friction and restitution defaults in [`PairProperties`], the
//! time step in [`timestep`].

#[cfg(feature = "app")]
pub mod app;
pub mod contact;
pub mod energy;
mod error;
mod hooks;
pub mod impacts;
mod material;
pub mod neighbors;
mod pipeline;
mod registry;
mod rod;
mod serde_vec;
pub mod timestep;
pub mod wall;
mod world;

pub use energy::{EnergyBalance, EnergyLedger};
pub use error::{DemError, Problem};
pub use hooks::{DemHooks, StockHooks};
pub use impacts::{Impact, ImpactLog};
pub use material::{Material, MaterialId, MaterialSet, PairProperties};
pub use pipeline::{
    CandidateSource, ContactOther, ContactRecord, DemPipeline, DemSettings, RodHandle, WallHandle,
    DEFAULT_PARALLEL_PAIRS, DEM_GROUP,
};
pub use rod::{RodBuilder, RodShape};
pub use timestep::PatternLaw;
pub use wall::{MeshSides, MeshWall, WallBuilder, WallMesh, WallShape};
pub use world::{
    ContactModel, ImpactSpeed, PairLaws, RodWorld, SnapshotError, TimeStepReport, WorldSnapshot,
    MAX_TIMED_KINDS, STOCK_TIME_STEP, WORLD_SNAPSHOT_FORMAT, WORLD_SNAPSHOT_VERSION,
};

/// World snapshots ([`RodWorld::save`], [`RodWorld::load`]): their parts.
pub mod snapshot {
    pub use crate::world::{
        BodySnapshot, ExpectedRodSnapshot, RodContactSnapshot, RodSnapshot, SnapshotError,
        WallContactSnapshot, WallShapeSnapshot, WallSnapshot, WorldSnapshot, WORLD_SNAPSHOT_FORMAT,
        WORLD_SNAPSHOT_VERSION,
    };
}

/// Everything a rapier app needs to add rods, with rapier's prelude.
pub mod prelude {
    pub use crate::contact::{ContactEnd, ContactPattern, LineLaw};
    pub use crate::{
        CandidateSource, ContactModel, ContactOther, ContactRecord, DemError, DemHooks,
        DemPipeline, DemSettings, Material, MaterialId, MaterialSet, MeshSides, PairProperties,
        RodBuilder, RodHandle, RodShape, RodWorld, WallBuilder, WallHandle, WallMesh,
    };
    pub use rapier3d_f64::prelude::*;
}

/// The README's Rust snippets, run as doc-tests so that they work as pasted.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
