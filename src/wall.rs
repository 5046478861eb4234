//! Walls: planar faces with a material. A wall is a rapier half-space or cuboid collider on a
//! fixed (or kinematic) body that the DEM knows the material of.

use crate::error::DemError;
use crate::material::MaterialId;
use rapier3d_f64::dynamics::RigidBodyBuilder;
use rapier3d_f64::geometry::{Collider, ColliderBuilder, SharedShape};
use rapier3d_f64::math::{Pose, Rotation, Vector};
use rapier3d_f64::parry::shape::TypedShape;

/// The planar geometry of a wall, in its collider's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WallShape {
    /// An infinite plane through the collider's origin, with this outward unit normal.
    HalfSpace {
        /// Outward unit normal, local frame.
        normal: Vector,
    },
    /// A box with these half extents (m): a rod touches the face that separates it best
    /// (the box face normal along which the rod penetrates least, as in the separating-axis
    /// test), treated as an unbounded plane.
    Cuboid {
        /// Half extents (m).
        half_extents: Vector,
    },
}

impl WallShape {
    /// The wall geometry of a collider, if it is a half-space or a cuboid.
    pub fn of_collider(collider: &Collider) -> Option<WallShape> {
        match collider.shape().as_typed_shape() {
            TypedShape::HalfSpace(h) => Some(WallShape::HalfSpace { normal: h.normal }),
            TypedShape::Cuboid(c) => Some(WallShape::Cuboid {
                half_extents: c.half_extents,
            }),
            _ => None,
        }
    }

    /// The plane (point, outward unit normal), in world space, that a rod whose axis runs
    /// between `a` and `b` with radius `r` touches, for the wall collider at `pose`.
    pub fn plane_for(&self, pose: &Pose, a: Vector, b: Vector) -> (Vector, Vector) {
        match *self {
            WallShape::HalfSpace { normal } => (pose.translation, pose.rotation * normal),
            WallShape::Cuboid { half_extents } => {
                let inv = pose.inverse();
                let (la, lb) = (inv.transform_point(a), inv.transform_point(b));
                // The face along which the rod's lowest axis point stands highest.
                let mut best = (f64::NEG_INFINITY, Vector::Z, 0.0);
                for axis in 0..3 {
                    for sign in [-1.0, 1.0] {
                        let h = half_extents[axis];
                        let low = (sign * la[axis]).min(sign * lb[axis]) - h;
                        if low > best.0 {
                            let mut n = Vector::ZERO;
                            n[axis] = sign;
                            best = (low, n, h);
                        }
                    }
                }
                let n = pose.rotation * best.1;
                (pose.transform_point(best.1 * best.2), n)
            }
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
