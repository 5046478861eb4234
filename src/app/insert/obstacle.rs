//! Obstacles that inserted rods keep clear of: planes and boxes given in the spec, and the
//! world's own DEM walls ([`world_obstacles`]).

use crate::contact::geometry::RodAxis;
use crate::error::DemError;
use crate::world::RodWorld;
use rapier3d_f64::math::{Pose, Vector};
use rapier3d_f64::parry::query;
use rapier3d_f64::parry::shape::{Segment, SharedShape, TypedShape};

/// An obstacle, as written in scene files:
///
/// - `{"plane": {"point": [x, y, z], "normal": [x, y, z]}}`: rods stay on the side the
///   normal points to (a wall's outward normal, into the space where the rods are);
/// - `{"box": {"center": [x, y, z], "half_extents": [x, y, z], "rotation": [x, y, z]}}`:
///   rods stay out of the box; `rotation` is an axis-angle vector in radians (default none).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ObstacleSpec {
    /// A half-space: the rods' side is where `normal` points.
    Plane {
        /// A point of the plane (m).
        point: [f64; 3],
        /// Normal towards the rods' side (any length).
        normal: [f64; 3],
    },
    /// A box the rods stay out of.
    Box {
        /// Centre (m).
        center: [f64; 3],
        /// Half extents (m), > 0.
        half_extents: [f64; 3],
        /// Axis-angle rotation (rad); default none.
        #[serde(default)]
        rotation: [f64; 3],
    },
}

/// A checked obstacle.
#[derive(Clone, Debug)]
pub enum Obstacle {
    /// Rods keep `(p - point) · normal >= r + clearance` at both axis ends.
    Plane {
        /// A point of the plane.
        point: Vector,
        /// Unit normal towards the rods.
        normal: Vector,
    },
    /// Rods keep their axis at least `r + clearance` from the box.
    Box {
        /// The box's frame.
        pose: Pose,
        /// Half extents (m).
        half_extents: Vector,
    },
    /// Rods keep their axis at least `r + clearance` from a collider's shape (a mesh wall's
    /// triangles), by parry's distance query.
    Shape {
        /// The shape's pose.
        pose: Pose,
        /// The shape.
        shape: SharedShape,
    },
}

/// Planes and boxes by value, shapes by identity (the same shared shape).
impl PartialEq for Obstacle {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (
                Obstacle::Plane { point, normal },
                Obstacle::Plane {
                    point: p,
                    normal: n,
                },
            ) => point == p && normal == n,
            (
                Obstacle::Box { pose, half_extents },
                Obstacle::Box {
                    pose: p,
                    half_extents: h,
                },
            ) => pose == p && half_extents == h,
            (Obstacle::Shape { pose, shape }, Obstacle::Shape { pose: p, shape: s }) => {
                pose == p && std::sync::Arc::ptr_eq(&shape.0, &s.0)
            }
            _ => false,
        }
    }
}

fn v3(a: [f64; 3]) -> Vector {
    Vector::new(a[0], a[1], a[2])
}

impl ObstacleSpec {
    /// The checked obstacle; field names start with `what`.
    pub fn resolve(&self, what: &str) -> Result<Obstacle, DemError> {
        let finite = |name: &str, a: [f64; 3]| {
            if a.iter().all(|x| x.is_finite()) {
                Ok(v3(a))
            } else {
                Err(DemError::invalid(
                    format!("{what}.{name}"),
                    format!("{a:?}"),
                    "must be three finite numbers",
                ))
            }
        };
        match *self {
            ObstacleSpec::Plane { point, normal } => {
                let n = finite("plane.normal", normal)?;
                if n.length() == 0.0 {
                    return Err(DemError::invalid(
                        format!("{what}.plane.normal"),
                        format!("{normal:?}"),
                        "must be a non-zero direction",
                    ));
                }
                Ok(Obstacle::Plane {
                    point: finite("plane.point", point)?,
                    normal: n.normalize(),
                })
            }
            ObstacleSpec::Box {
                center,
                half_extents,
                rotation,
            } => {
                let h = finite("box.half_extents", half_extents)?;
                if !h.cmpgt(Vector::ZERO).all() {
                    return Err(DemError::invalid(
                        format!("{what}.box.half_extents"),
                        format!("{half_extents:?}"),
                        "must be positive lengths in metres",
                    ));
                }
                Ok(Obstacle::Box {
                    pose: Pose::from_parts(
                        finite("box.center", center)?,
                        crate::app::scene::check_rotation(
                            &format!("{what}.box.rotation"),
                            rotation,
                        )?,
                    ),
                    half_extents: h,
                })
            }
        }
    }
}

impl Obstacle {
    /// Whether the rod keeps `clearance` (m) from the obstacle.
    pub fn is_clear(&self, rod: &RodAxis, clearance: f64) -> bool {
        let gap = rod.radius + clearance;
        let (a, b) = (rod.point(-rod.half_length), rod.point(rod.half_length));
        match *self {
            Obstacle::Plane { point, normal } => {
                (a - point).dot(normal) >= gap && (b - point).dot(normal) >= gap
            }
            Obstacle::Box { pose, half_extents } => {
                let inv = pose.inverse();
                segment_box_distance_sq(
                    inv.transform_point(a),
                    inv.transform_point(b),
                    half_extents,
                ) >= gap * gap
            }
            Obstacle::Shape {
                ref pose,
                ref shape,
            } => {
                let axis = Segment::new(a, b);
                // parry answers an error only for pairs it has no algorithm for; such a shape
                // is never made an obstacle (see `push_world_obstacles`), and if one were, the
                // rod is taken as blocked rather than let through.
                query::distance(pose, shape.as_ref(), &Pose::IDENTITY, &axis)
                    .is_ok_and(|d| d.distance >= gap)
            }
        }
    }
}

/// Squared distance from the segment `[a, b]` to the box `|x_k| <= h_k`, exactly: the squared
/// distance of `a + t (b - a)` to the box is convex and quadratic between the `t` where the
/// point crosses a face plane, so its minimum is at a crossing or at a piece's vertex.
pub fn segment_box_distance_sq(a: Vector, b: Vector, h: Vector) -> f64 {
    let d = b - a;
    let dist_sq = |t: f64| {
        let p = a + d * t;
        (p.abs() - h).max(Vector::ZERO).length_squared()
    };
    let mut cuts = [0.0f64; 8];
    let mut n = 0;
    cuts[n] = 0.0;
    n += 1;
    cuts[n] = 1.0;
    n += 1;
    for k in 0..3 {
        if d[k] != 0.0 {
            for bound in [-h[k], h[k]] {
                let t = (bound - a[k]) / d[k];
                if t > 0.0 && t < 1.0 {
                    // up to 2 crossings per axis are kept (6 in all with the two ends)
                    if n < cuts.len() {
                        cuts[n] = t;
                        n += 1;
                    }
                }
            }
        }
    }
    let cuts = &mut cuts[..n];
    cuts.sort_by(f64::total_cmp);
    let mut best = f64::INFINITY;
    for w in cuts.windows(2) {
        let (t0, t1) = (w[0], w[1]);
        // On one piece every coordinate is either inside its slab (no term) or beyond one
        // fixed face: the sum is a quadratic c2 t² + c1 t + c0, minimised exactly.
        let mid = a + d * (0.5 * (t0 + t1));
        let (mut c2, mut c1) = (0.0, 0.0);
        for k in 0..3 {
            let face = if mid[k] > h[k] {
                h[k]
            } else if mid[k] < -h[k] {
                -h[k]
            } else {
                continue;
            };
            c2 += d[k] * d[k];
            c1 += 2.0 * d[k] * (a[k] - face);
        }
        let t = if c2 > 0.0 {
            (-c1 / (2.0 * c2)).clamp(t0, t1)
        } else {
            t0
        };
        best = best.min(dist_sq(t)).min(dist_sq(t0)).min(dist_sq(t1));
    }
    best
}

/// The world's DEM walls as obstacles (half-spaces and cuboids at their colliders' poses).
pub fn world_obstacles(world: &RodWorld) -> Vec<Obstacle> {
    let mut out = Vec::new();
    push_world_obstacles(world, &mut out);
    out
}

/// [`world_obstacles`] into a kept buffer.
pub(crate) fn push_world_obstacles(world: &RodWorld, out: &mut Vec<Obstacle>) {
    for (handle, _) in world.dem.walls() {
        let Some(co) = world.physics.colliders.get(handle.collider) else {
            continue;
        };
        let pose = *co.position();
        // by the collider's shape type: [`WallShape::of_collider`] would rebuild a mesh's
        // features at every call (a pour calls this at every step it has rods due)
        match co.shape().as_typed_shape() {
            TypedShape::HalfSpace(h) => out.push(Obstacle::Plane {
                point: pose.translation,
                normal: (pose.rotation * h.normal).normalize(),
            }),
            TypedShape::Cuboid(c) => out.push(Obstacle::Box {
                pose,
                half_extents: c.half_extents,
            }),
            TypedShape::TriMesh(_) => out.push(Obstacle::Shape {
                pose,
                shape: co.shared_shape().clone(),
            }),
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against a dense sampling of the segment (the sampled minimum is an upper bound that
    /// converges to the exact one).
    #[test]
    fn segment_box_distance_matches_sampling() {
        let h = Vector::new(0.5, 0.3, 0.2);
        let cases = [
            (Vector::new(1.0, 1.0, 1.0), Vector::new(2.0, -1.0, 0.5)),
            (Vector::new(-1.0, 0.1, 0.0), Vector::new(1.0, 0.1, 0.0)),
            (Vector::new(0.7, 0.4, -0.9), Vector::new(0.6, -0.5, 0.9)),
            (Vector::new(0.9, 0.9, 0.9), Vector::new(0.9, 0.9, 0.9)),
        ];
        for (a, b) in cases {
            let exact = segment_box_distance_sq(a, b, h).sqrt();
            let sampled = (0..=100_000)
                .map(|i| {
                    let p = a + (b - a) * (i as f64 / 100_000.0);
                    (p.abs() - h).max(Vector::ZERO).length()
                })
                .fold(f64::INFINITY, f64::min);
            assert!(
                exact <= sampled + 1e-12 && sampled - exact < 1e-4,
                "{exact} {sampled}"
            );
        }
        // a segment through the box
        assert_eq!(
            segment_box_distance_sq(Vector::new(-1.0, 0.0, 0.0), Vector::new(1.0, 0.0, 0.0), h),
            0.0
        );
    }
}
