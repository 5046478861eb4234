//! Walls: fixed or kinematic colliders that rods touch with the paper's wall laws, made of
//! faces, edges and vertices ([`geometry`]). A wall is a rapier half-space, cuboid or
//! triangle-mesh collider on a fixed or kinematic body (or on none: rapier's usual ground)
//! that the DEM knows the material of.
//!
//! | module | what |
//! |---|---|
//! | [`geometry`] | a wall as faces, edges and vertices; the half-space and the cuboid |
//! | [`mesh`] | [`WallMesh`]: welded triangle meshes, from buffers or STL files |
//! | [`stl`] | reading ASCII and binary STL |
//! | [`mesh_features`] | a mesh's faces, convex edges and vertices, and its tolerances |
//! | [`shapes`] | generated meshes: silo, hoppers, drum |
//! | [`motion`] | [`WallMotion`]: the schedule of a kinematic (moving) wall |

pub mod geometry;
pub mod mesh;
pub mod mesh_features;
pub mod motion;
pub mod shapes;
pub mod stl;

pub use geometry::{Feature, WallGeometry};
pub use mesh::{DroppedTriangles, WallMesh};
pub use mesh_features::MeshSides;
pub use motion::{MotionPhase, WallMotion};

use crate::error::{self, DemError};
use crate::material::MaterialId;
use rapier3d_f64::dynamics::RigidBodyBuilder;
use rapier3d_f64::geometry::{Collider, ColliderBuilder, SharedShape};
use rapier3d_f64::math::{Pose, Rotation, Vector};
use rapier3d_f64::parry::shape::TypedShape;
use std::path::Path;
use std::sync::Arc;

/// A triangle-mesh wall: the mesh, the sides rods touch, its contact features and the rapier
/// shape (a `TriMesh`, so rapier's queries and the app's other colliders see the wall), all
/// built once by [`MeshWall::new`].
#[derive(Clone)]
pub struct MeshWall {
    mesh: WallMesh,
    sides: MeshSides,
    geometry: WallGeometry,
    shape: SharedShape,
}

impl MeshWall {
    /// The features of `mesh` touched from `sides`, and its rapier shape. Errors: a one-sided
    /// mesh wound inconsistently.
    pub fn new(mesh: WallMesh, sides: MeshSides) -> Result<Self, DemError> {
        let geometry = mesh_features::mesh_geometry(&mesh, sides)?;
        let shape = SharedShape::trimesh(mesh.vertices().to_vec(), mesh.triangles().to_vec())
            .map_err(|e| DemError::invalid("mesh", e.to_string(), "rapier refused the mesh"))?;
        Ok(MeshWall {
            mesh,
            sides,
            geometry,
            shape,
        })
    }

    /// The mesh (m, collider frame).
    pub fn mesh(&self) -> &WallMesh {
        &self.mesh
    }

    /// The sides rods touch.
    pub fn sides(&self) -> MeshSides {
        self.sides
    }

    /// The contact features.
    pub fn geometry(&self) -> &WallGeometry {
        &self.geometry
    }
}

impl PartialEq for MeshWall {
    fn eq(&self, other: &Self) -> bool {
        // the features and the shape follow from these two
        self.mesh == other.mesh && self.sides == other.sides
    }
}

impl std::fmt::Debug for MeshWall {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MeshWall")
            .field("vertices", &self.mesh.vertices().len())
            .field("triangles", &self.mesh.triangles().len())
            .field("sides", &self.sides)
            .field("edges", &self.geometry.edges.len())
            .field("vertex_features", &self.geometry.vertices.len())
            .finish()
    }
}

/// The shape of a wall, in its collider's frame.
#[derive(Clone, Debug, PartialEq)]
pub enum WallShape {
    /// An infinite plane through the collider's origin, with this outward unit normal.
    HalfSpace {
        /// Outward unit normal, local frame.
        normal: Vector,
    },
    /// A finite box with these half extents (m): six faces, twelve edges, eight vertices.
    Cuboid {
        /// Half extents (m).
        half_extents: Vector,
    },
    /// A triangle mesh (m), two-sided unless built one-sided.
    Mesh(Arc<MeshWall>),
}

impl WallShape {
    /// The wall shape of a collider, if it is a half-space, a cuboid or a triangle mesh (taken
    /// two-sided, welded at the default tolerance).
    pub fn of_collider(collider: &Collider) -> Option<WallShape> {
        match collider.shape().as_typed_shape() {
            TypedShape::HalfSpace(h) => Some(WallShape::HalfSpace { normal: h.normal }),
            TypedShape::Cuboid(c) => Some(WallShape::Cuboid {
                half_extents: c.half_extents,
            }),
            TypedShape::TriMesh(t) => {
                let mesh = WallMesh::new(t.vertices().to_vec(), t.indices().to_vec()).ok()?;
                let wall = MeshWall::new(mesh, MeshSides::TwoSided).ok()?;
                Some(WallShape::Mesh(Arc::new(wall)))
            }
            _ => None,
        }
    }

    /// Its contact features.
    pub fn geometry(&self) -> WallGeometry {
        match self {
            WallShape::HalfSpace { normal } => WallGeometry::half_space(normal.normalize()),
            WallShape::Cuboid { half_extents } => WallGeometry::cuboid(*half_extents),
            WallShape::Mesh(m) => m.geometry.clone(),
        }
    }
}

/// A finite translation and a finite unit rotation.
fn check_pose(argument: &'static str, pose: &Pose) -> Result<(), DemError> {
    error::finite_vector(argument, pose.translation)?;
    error::unit_rotation(argument, pose.rotation)?;
    Ok(())
}

/// Builds a wall: a fixed body with a half-space, cuboid or triangle-mesh collider, and its
/// material. The pose defaults to the identity (the plane's own pose for [`WallBuilder::plane`]).
/// With [`WallBuilder::moving`] the body is kinematic and follows a [`WallMotion`] instead
/// (applied by [`crate::RodWorld::step`]).
///
/// ```no_run
/// use rapier_rods::prelude::*;
/// use rapier_rods::wall::shapes;
/// let materials = MaterialSet::paper();
/// let abs = materials.id("abs").unwrap();
/// // a drum of radius 0.1 m and length 0.2 m, 48 segments, its axis along y
/// let drum = WallBuilder::mesh(shapes::drum(0.1, 0.2, 48)?, abs)?;
/// // an STL file in millimetres, lifted by 5 cm
/// let part = WallBuilder::stl("part.stl", 1e-3, abs)?.translation(Vector::new(0.0, 0.0, 0.05));
/// # Ok::<(), rapier_rods::DemError>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
#[must_use]
pub struct WallBuilder {
    /// The geometry.
    pub shape: WallShape,
    /// Pose of the collider.
    pub pose: Pose,
    /// The material.
    pub material: MaterialId,
    /// The schedule of a moving wall (`None`: fixed, the default).
    pub motion: Option<WallMotion>,
    /// The first bad argument given to a builder method, reported at insertion
    /// ([`WallBuilder::check`]).
    fault: Option<DemError>,
}

impl WallBuilder {
    /// A wall of `shape` at `pose`, its arguments not yet checked.
    pub(crate) fn with(shape: WallShape, pose: Pose, material: MaterialId) -> Self {
        WallBuilder {
            shape,
            pose,
            material,
            motion: None,
            fault: None,
        }
    }

    /// Keeps the first error of a builder method.
    fn note(&mut self, result: Result<(), DemError>) {
        if let (None, Err(e)) = (&self.fault, result) {
            self.fault = Some(e);
        }
    }

    /// The plane through `point` (m, finite) with outward normal `normal` (any finite
    /// non-zero length), as a half-space.
    pub fn plane(point: Vector, normal: Vector, material: MaterialId) -> Self {
        let unit = error::direction("WallBuilder::plane(normal)", normal);
        let rotation = match &unit {
            Ok(n) => Rotation::from_rotation_arc(Vector::Z, *n),
            Err(_) => Rotation::IDENTITY,
        };
        let mut wall = Self::with(
            WallShape::HalfSpace { normal: Vector::Z },
            Pose::from_parts(point, rotation),
            material,
        );
        wall.note(error::finite_vector("WallBuilder::plane(point)", point).map(drop));
        wall.note(unit.map(drop));
        wall
    }

    /// A box of half extents `half_extents` (m, each > 0) at `pose`.
    pub fn cuboid(half_extents: Vector, pose: Pose, material: MaterialId) -> Self {
        let mut wall = Self::with(WallShape::Cuboid { half_extents }, pose, material);
        for k in 0..3 {
            wall.note(
                error::positive("WallBuilder::cuboid(half_extents)", half_extents[k]).map(drop),
            );
        }
        wall.note(check_pose("WallBuilder::cuboid(pose)", &pose));
        wall
    }

    /// A two-sided triangle-mesh wall (the mesh in metres, collider frame) at the identity
    /// pose. Errors: a mesh rapier refuses.
    pub fn mesh(mesh: WallMesh, material: MaterialId) -> Result<Self, DemError> {
        Self::mesh_with_sides(mesh, MeshSides::TwoSided, material)
    }

    /// A triangle-mesh wall touched from `sides`. Errors: a one-sided mesh wound
    /// inconsistently.
    pub fn mesh_with_sides(
        mesh: WallMesh,
        sides: MeshSides,
        material: MaterialId,
    ) -> Result<Self, DemError> {
        Ok(Self::with(
            WallShape::Mesh(Arc::new(MeshWall::new(mesh, sides)?)),
            Pose::IDENTITY,
            material,
        ))
    }

    /// A two-sided wall from an STL file (ASCII or binary), its coordinates times `scale`
    /// (metres per file unit), at the identity pose. Errors name the file and where in it.
    pub fn stl(path: impl AsRef<Path>, scale: f64, material: MaterialId) -> Result<Self, DemError> {
        Self::mesh(WallMesh::read_stl(path, scale)?, material)
    }

    /// Pose of the collider (m, a unit rotation).
    pub fn pose(mut self, pose: Pose) -> Self {
        self.note(check_pose("WallBuilder::pose", &pose));
        self.pose = pose;
        self
    }

    /// Position of the collider's origin (m, finite).
    pub fn translation(mut self, t: Vector) -> Self {
        self.note(error::finite_vector("WallBuilder::translation", t).map(drop));
        self.pose.translation = t;
        self
    }

    /// The first bad argument given to the builder's methods, then the fields as they are
    /// (see [`WallBuilder::validate`]). [`crate::DemPipeline::insert_wall`] calls it.
    pub fn check(&self) -> Result<(), DemError> {
        if let Some(e) = &self.fault {
            return Err(e.clone());
        }
        check_pose("WallBuilder.pose", &self.pose)?;
        if let WallShape::Cuboid { half_extents } = self.shape {
            for k in 0..3 {
                error::positive("WallBuilder.shape.half_extents", half_extents[k])?;
            }
        }
        if let WallShape::HalfSpace { normal } = self.shape {
            error::direction("WallBuilder.shape.normal", normal)?;
        }
        Ok(())
    }

    /// Makes the wall move: a kinematic body whose velocities follow `motion`, about the
    /// collider's origin (the pose's translation). Default: fixed.
    pub fn moving(mut self, motion: WallMotion) -> Self {
        self.motion = Some(motion);
        self
    }

    /// Checks the geometry; `what` names the wall in errors.
    pub fn validate(&self, what: &str) -> Result<(), DemError> {
        if let Some(e) = &self.fault {
            return Err(e.clone());
        }
        let t = self.pose.translation;
        if !t.is_finite() {
            return Err(DemError::invalid(
                format!("{what}.position"),
                format!("{t:?}"),
                "must be finite (m)",
            ));
        }
        let q = self.pose.rotation;
        if !(q.is_finite() && (q.length() - 1.0).abs() < 1e-9) {
            return Err(DemError::invalid(
                format!("{what}.rotation"),
                format!("{q:?}"),
                "must be a finite unit quaternion",
            ));
        }
        if let WallShape::Cuboid { half_extents } = self.shape {
            for (i, name) in ["x", "y", "z"].iter().enumerate() {
                if !(half_extents[i] > 0.0 && half_extents[i].is_finite()) {
                    return Err(DemError::invalid(
                        format!("{what}.half_extents.{name}"),
                        half_extents[i],
                        "must be a positive length in metres",
                    ));
                }
            }
        }
        Ok(())
    }

    /// The body: fixed, or velocity-based kinematic for a moving wall (at rest until the
    /// world sets its velocities).
    pub fn body(&self) -> RigidBodyBuilder {
        match self.motion {
            None => RigidBodyBuilder::fixed().pose(self.pose),
            Some(_) => RigidBodyBuilder::kinematic_velocity_based().pose(self.pose),
        }
    }

    /// The collider; a moving wall's has zero density, so that its body's centre of mass,
    /// about which rapier turns it, is the body's origin.
    pub fn collider(&self) -> ColliderBuilder {
        match self.motion {
            Some(_) => self.shape_collider().density(0.0),
            None => self.shape_collider(),
        }
    }

    fn shape_collider(&self) -> ColliderBuilder {
        match &self.shape {
            WallShape::HalfSpace { normal } => {
                ColliderBuilder::new(SharedShape::halfspace(normal.normalize()))
            }
            WallShape::Cuboid { half_extents } => {
                ColliderBuilder::cuboid(half_extents.x, half_extents.y, half_extents.z)
            }
            WallShape::Mesh(m) => ColliderBuilder::new(m.shape.clone()),
        }
    }
}
