//! Walls: fixed or kinematic colliders that rods touch with the paper's wall laws, made of
//! faces, edges and vertices ([`geometry`]). A wall is a rapier half-space or cuboid collider
//! on a fixed or kinematic body (or on none: rapier's usual ground) that the DEM knows the
//! material of.

pub mod geometry;

pub use geometry::{Feature, WallGeometry};

use crate::error::DemError;
use crate::material::MaterialId;
use rapier3d_f64::dynamics::RigidBodyBuilder;
use rapier3d_f64::geometry::{Collider, ColliderBuilder, SharedShape};
use rapier3d_f64::math::{Pose, Rotation, Vector};
use rapier3d_f64::parry::shape::TypedShape;

/// The shape of a wall, in its collider's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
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
}

impl WallShape {
    /// The wall shape of a collider, if it is a half-space or a cuboid.
    pub fn of_collider(collider: &Collider) -> Option<WallShape> {
        match collider.shape().as_typed_shape() {
            TypedShape::HalfSpace(h) => Some(WallShape::HalfSpace { normal: h.normal }),
            TypedShape::Cuboid(c) => Some(WallShape::Cuboid {
                half_extents: c.half_extents,
            }),
            _ => None,
        }
    }

    /// Its contact features.
    pub fn geometry(&self) -> WallGeometry {
        match *self {
            WallShape::HalfSpace { normal } => WallGeometry::half_space(normal.normalize()),
            WallShape::Cuboid { half_extents } => WallGeometry::cuboid(half_extents),
        }
    }
}

/// Builds a wall: a fixed body with a half-space or cuboid collider, and its material.
#[derive(Clone, Debug, PartialEq)]
pub struct WallBuilder {
    /// The geometry.
    pub shape: WallShape,
    /// Pose of the collider.
    pub pose: Pose,
    /// The material.
    pub material: MaterialId,
}

impl WallBuilder {
    /// The plane through `point` with outward normal `normal` (any length), as a half-space.
    pub fn plane(point: Vector, normal: Vector, material: MaterialId) -> Self {
        WallBuilder {
            shape: WallShape::HalfSpace { normal: Vector::Z },
            pose: Pose::from_parts(
                point,
                Rotation::from_rotation_arc(Vector::Z, normal.normalize()),
            ),
            material,
        }
    }

    /// A box of half extents `half_extents` (m) at `pose`.
    pub fn cuboid(half_extents: Vector, pose: Pose, material: MaterialId) -> Self {
        WallBuilder {
            shape: WallShape::Cuboid { half_extents },
            pose,
            material,
        }
    }

    /// Checks the geometry; `what` names the wall in errors.
    pub fn validate(&self, what: &str) -> Result<(), DemError> {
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

    /// The fixed body.
    pub fn body(&self) -> RigidBodyBuilder {
        RigidBodyBuilder::fixed().pose(self.pose)
    }

    /// The collider.
    pub fn collider(&self) -> ColliderBuilder {
        match self.shape {
            WallShape::HalfSpace { normal } => {
                ColliderBuilder::new(SharedShape::halfspace(normal.normalize()))
            }
            WallShape::Cuboid { half_extents } => {
                ColliderBuilder::cuboid(half_extents.x, half_extents.y, half_extents.z)
            }
        }
    }
}
