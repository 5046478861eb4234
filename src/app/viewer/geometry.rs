//! `geometry.json`: the shapes of a run's rods and walls, written by the run beside
//! `trajectory.csv` so that the viewer can draw what the trajectory moves.
//!
//! The file is one JSON object (SI units: metres, m/s²; quaternions as `[x, y, z, w]`, the
//! same order as `qx,qy,qz,qw` in `trajectory.csv`). Every coordinate is in the world frame
//! of the run (the scene's frame: for a chute scene x down the slope, z along the chute's
//! normal).
//!
//! | field | meaning |
//! |---|---|
//! | `format` | `"rapier-rods geometry"` |
//! | `version` | `1` |
//! | `gravity` | gravity `[gx, gy, gz]` (m/s²): tells the viewer which way is down |
//! | `rods[i].radius` | radius r of the cylinder and its caps (m) |
//! | `rods[i].length` | length L of the cylindrical part, caps excluded (m); the rod's axis is its body's local z |
//! | `rods[i].material` | the material's name in the scene |
//! | `rods[i].fixed` | whether the rod is immovable (a fixed body); for a rod removed during the run (a sink's), whether it was inserted fixed |
//! | `empty_samples` | the stretches of samples that had no rod (before a pour, after a sink emptied the run), each `[first, last]` sample time (s); absent if every sample had one. No sample writes a trajectory row without a rod, so this is how the viewer knows when there was none |
//! | `walls[j].kind` | `"plane"`, `"cuboid"` or `"mesh"` |
//! | `walls[j].material` | the material's name |
//! | plane `point`, `normal` | a point of the plane (m) and its outward unit normal: the solid is on the side the normal points away from |
//! | cuboid `center`, `rotation`, `half_extents` | the box's centre (m), orientation (unit quaternion `[x, y, z, w]`) and half extents along its own axes (m) |
//! | mesh `vertices`, `triangles` | corner positions (m) and triangles as three indices into `vertices` |
//!
//! `rods[i]` is rod `i` of `trajectory.csv` (scene order); `walls` are in registration order
//! (`wallN` of `contacts.csv`).

use crate::app::output::{write_atomic, OutputError};
use crate::wall::WallGeometry;
use crate::world::RodWorld;
use rapier3d_f64::math::{Pose, Vector};
use rapier3d_f64::parry::shape::TypedShape;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::Path;

/// The value of `format` in `geometry.json`.
pub const GEOMETRY_FORMAT: &str = "rapier-rods geometry";
/// The version of `geometry.json` this crate writes and reads.
pub const GEOMETRY_VERSION: u32 = 1;

/// What `geometry.json` holds (see the module documentation for units).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunGeometry {
    /// Always [`GEOMETRY_FORMAT`].
    pub format: String,
    /// Always [`GEOMETRY_VERSION`].
    pub version: u32,
    /// Gravity (m/s²).
    pub gravity: [f64; 3],
    /// The rods, in the order of `trajectory.csv`.
    pub rods: Vec<RodRecord>,
    /// The walls, in registration order.
    pub walls: Vec<WallRecord>,
    /// The stretches of samples that had no rod, each its first and last sample time (s): a
    /// scene that starts empty before a pour, a run a sink empties. A sample writes a row of
    /// `trajectory.csv` for each rod present, so these samples have none; this gives them to
    /// the viewer. Empty (and not written) if every sample had a rod.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub empty_samples: Vec<[f64; 2]>,
}

/// One rod's shape and kind.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RodRecord {
    /// Radius of the cylinder and caps (m).
    pub radius: f64,
    /// Length of the cylindrical part, caps excluded (m).
    pub length: f64,
    /// Material name.
    pub material: String,
    /// Whether the rod is immovable.
    pub fixed: bool,
}

/// One wall, in world coordinates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum WallRecord {
    /// An unbounded plane (a half-space's boundary).
    Plane {
        /// Material name.
        material: String,
        /// A point of the plane (m).
        point: [f64; 3],
        /// Outward unit normal.
        normal: [f64; 3],
    },
    /// A box.
    Cuboid {
        /// Material name.
        material: String,
        /// Centre (m).
        center: [f64; 3],
        /// Orientation, unit quaternion `[x, y, z, w]`.
        rotation: [f64; 4],
        /// Half extents along the box's own axes (m).
        half_extents: [f64; 3],
    },
    /// A triangle mesh (any other wall, from its contact faces).
    Mesh {
        /// Material name.
        material: String,
        /// Corner positions (m).
        vertices: Vec<[f64; 3]>,
        /// Triangles, as indices into `vertices`.
        triangles: Vec<[u32; 3]>,
    },
}

impl WallRecord {
    /// The wall's material name.
    pub fn material(&self) -> &str {
        match self {
            WallRecord::Plane { material, .. }
            | WallRecord::Cuboid { material, .. }
            | WallRecord::Mesh { material, .. } => material,
        }
    }
}

impl RunGeometry {
    /// The rods and walls of `world`, as they are now (walls do not move in a run).
    pub fn of_world(world: &RodWorld) -> RunGeometry {
        let materials = world.dem.materials();
        let rods: Vec<RodRecord> = world
            .dem
            .rods()
            .enumerate()
            .map(|(i, (handle, shape, material))| RodRecord {
                radius: shape.radius,
                length: shape.length,
                material: materials.name_of(material).to_string(),
                // a removed rod (a sink's) has no body left: it is what it was inserted as
                fixed: if world.dem.is_removed(i) {
                    world.dem.inserted_fixed(i)
                } else {
                    world
                        .physics
                        .bodies
                        .get(handle.body)
                        .is_none_or(|b| !b.is_dynamic())
                },
            })
            .collect();
        let mut walls = Vec::new();
        for (handle, material) in world.dem.walls() {
            // A wall whose collider the app removed has nothing left to draw.
            let Some(collider) = world.physics.colliders.get(handle.collider) else {
                continue;
            };
            let material = materials.name_of(material).to_string();
            let pose = *collider.position();
            match collider.shape().as_typed_shape() {
                TypedShape::HalfSpace(h) => walls.push(WallRecord::Plane {
                    material,
                    point: pose.translation.to_array(),
                    normal: (pose.rotation * h.normal).normalize().to_array(),
                }),
                TypedShape::Cuboid(c) => {
                    let q = pose.rotation;
                    walls.push(WallRecord::Cuboid {
                        material,
                        center: pose.translation.to_array(),
                        rotation: [q.x, q.y, q.z, q.w],
                        half_extents: c.half_extents.to_array(),
                    });
                }
                // Any other wall is drawn from the faces the contacts see, so that whatever
                // shape the DEM learns to use as a wall shows as it acts.
                _ => {
                    if let Some(g) = world.dem.wall_geometry(handle.index) {
                        walls.extend(records_of_faces(g, &pose, &material));
                    }
                }
            }
        }
        RunGeometry {
            format: GEOMETRY_FORMAT.to_string(),
            version: GEOMETRY_VERSION,
            gravity: world.physics.gravity.to_array(),
            empty_samples: Vec::new(),
            rods,
            walls,
        }
    }
}

/// The faces of `g` at `pose`: unbounded faces as planes, the bounded ones as one mesh whose
/// polygons are split into triangle fans (corners shared between faces are stored once).
fn records_of_faces(g: &WallGeometry, pose: &Pose, material: &str) -> Vec<WallRecord> {
    let mut records = Vec::new();
    let mut vertices: Vec<[f64; 3]> = Vec::new();
    let mut index: HashMap<[u64; 3], u32> = HashMap::new();
    let mut triangles = Vec::new();
    let mut vertex = |p: Vector| -> u32 {
        let p = pose.transform_point(p).to_array();
        *index.entry(p.map(f64::to_bits)).or_insert_with(|| {
            vertices.push(p);
            (vertices.len() - 1) as u32
        })
    };
    for face in &g.faces {
        if face.sides == 0 {
            records.push(WallRecord::Plane {
                material: material.to_string(),
                point: pose.transform_point(face.point).to_array(),
                normal: (pose.rotation * face.normal).normalize().to_array(),
            });
            continue;
        }
        // Each side starts at a corner, in order around the polygon.
        let corners: Vec<u32> = face.sides().iter().map(|s| vertex(s.point)).collect();
        for k in 1..corners.len() - 1 {
            triangles.push([corners[0], corners[k], corners[k + 1]]);
        }
    }
    if !triangles.is_empty() {
        records.push(WallRecord::Mesh {
            material: material.to_string(),
            vertices,
            triangles,
        });
    }
    records
}

/// Writes `geometry.json` for `world` at `path`, whole (temporary name, then rename), with
/// the stretches of samples without a rod, `empty_samples` (s, see
/// [`RunGeometry::empty_samples`]).
pub fn write_geometry_json(
    path: &Path,
    world: &RodWorld,
    empty_samples: &[[f64; 2]],
) -> Result<(), OutputError> {
    let geometry = RunGeometry {
        empty_samples: empty_samples.to_vec(),
        ..RunGeometry::of_world(world)
    };
    // Finite by construction (the run stops on a non-finite rod; walls are checked when
    // built), so serialisation cannot fail on NaN; a failure would still be reported.
    let json = serde_json::to_string_pretty(&geometry).map_err(|e| OutputError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidInput, e),
    })?;
    write_atomic(path, |w| w.write_all(json.as_bytes()))
}

/// Checks a parsed `geometry.json`: the format and version, and every length, direction and
/// index; the error names the field (`rods[3].radius = -0.001: ...`).
pub fn check_geometry(g: &RunGeometry) -> Result<(), String> {
    if g.format != GEOMETRY_FORMAT {
        return Err(format!(
            "format = {:?}: expected {GEOMETRY_FORMAT:?}",
            g.format
        ));
    }
    if g.version != GEOMETRY_VERSION {
        return Err(format!(
            "version = {}: this viewer reads version {GEOMETRY_VERSION}",
            g.version
        ));
    }
    finite("gravity", &g.gravity)?;
    for (i, &[first, last]) in g.empty_samples.iter().enumerate() {
        if !(first.is_finite() && last.is_finite() && first <= last) {
            return Err(format!(
                "empty_samples[{i}] = [{first}, {last}]: must be two finite times in seconds, \
                 the first no later than the last"
            ));
        }
    }
    for (i, r) in g.rods.iter().enumerate() {
        if !(r.radius > 0.0 && r.radius.is_finite()) {
            return Err(format!(
                "rods[{i}].radius = {}: must be a positive length in metres",
                r.radius
            ));
        }
        if !(r.length >= 0.0 && r.length.is_finite()) {
            return Err(format!(
                "rods[{i}].length = {}: must be a length >= 0 in metres",
                r.length
            ));
        }
    }
    for (j, w) in g.walls.iter().enumerate() {
        let field = |name: &str| format!("walls[{j}].{name}");
        match w {
            WallRecord::Plane { point, normal, .. } => {
                finite(&field("point"), point)?;
                direction(&field("normal"), normal)?;
            }
            WallRecord::Cuboid {
                center,
                rotation,
                half_extents,
                ..
            } => {
                finite(&field("center"), center)?;
                direction(&field("rotation"), rotation)?;
                for (k, h) in half_extents.iter().enumerate() {
                    if !(*h > 0.0 && h.is_finite()) {
                        return Err(format!(
                            "{}[{k}] = {h}: must be a positive length in metres",
                            field("half_extents")
                        ));
                    }
                }
            }
            WallRecord::Mesh {
                vertices,
                triangles,
                ..
            } => {
                for (k, v) in vertices.iter().enumerate() {
                    finite(&format!("{}[{k}]", field("vertices")), v)?;
                }
                for (k, t) in triangles.iter().enumerate() {
                    if let Some(bad) = t.iter().find(|&&i| i as usize >= vertices.len()) {
                        return Err(format!(
                            "{}[{k}] = {t:?}: index {bad} is past the {} vertices",
                            field("triangles"),
                            vertices.len()
                        ));
                    }
                }
            }
        }
    }
    Ok(())
}

fn finite(field: &str, v: &[f64]) -> Result<(), String> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(format!("{field} = {v:?}: must be finite"))
    }
}

fn direction(field: &str, v: &[f64]) -> Result<(), String> {
    finite(field, v)?;
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    if (norm - 1.0).abs() > 1e-6 {
        return Err(format!("{field} = {v:?}: must have length 1 (has {norm})"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::scene::Scene;
    use crate::material::MaterialSet;
    use crate::wall::WallBuilder;
    use rapier3d_f64::math::Rotation;

    #[test]
    fn chute_planes_are_in_world_coordinates() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/chute_brass_a.json");
        let built = Scene::load(Path::new(path)).unwrap().build().unwrap();
        let g = RunGeometry::of_world(&built.world);
        check_geometry(&g).unwrap();
        assert_eq!(g.rods.len(), 6);
        assert_eq!(g.rods[0].material, "brass");
        assert!((g.rods[0].radius - 1.98e-3).abs() < 1e-15);
        assert_eq!(
            g.rods.iter().map(|r| r.fixed).collect::<Vec<_>>(),
            [false, false, false, false, true, true]
        );
        let planes: Vec<([f64; 3], [f64; 3])> = g
            .walls
            .iter()
            .map(|w| match w {
                WallRecord::Plane { point, normal, .. } => (*point, *normal),
                other => panic!("{other:?}"),
            })
            .collect();
        let expected = [
            ([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
            ([0.0, -0.15, 0.0], [0.0, 1.0, 0.0]),
            ([0.0, 0.15, 0.0], [0.0, -1.0, 0.0]),
        ];
        assert_eq!(planes.len(), 3);
        for ((p, n), (ep, en)) in planes.iter().zip(expected) {
            for k in 0..3 {
                assert!((p[k] - ep[k]).abs() < 1e-12, "{p:?}");
                assert!((n[k] - en[k]).abs() < 1e-12, "{n:?}");
            }
        }
        assert_eq!(g.gravity[1], 0.0);
        assert!(g.gravity[0] > 0.0 && g.gravity[2] < 0.0);
    }

    #[test]
    fn cuboid_keeps_its_pose_and_faces_make_a_closed_mesh() {
        let mut world = RodWorld::new(MaterialSet::paper());
        let abs = world.dem.materials().id("abs").unwrap();
        let rotation = Rotation::from_rotation_z(0.3);
        let pose = Pose::from_parts(Vector::new(1.0, 2.0, 3.0), rotation);
        let h = Vector::new(0.1, 0.2, 0.3);
        world
            .insert_wall(WallBuilder::cuboid(h, pose, abs))
            .unwrap();
        let g = RunGeometry::of_world(&world);
        match &g.walls[0] {
            WallRecord::Cuboid {
                center,
                rotation: q,
                half_extents,
                material,
            } => {
                assert_eq!(material, "abs");
                assert_eq!(*center, [1.0, 2.0, 3.0]);
                assert_eq!(*q, [rotation.x, rotation.y, rotation.z, rotation.w]);
                assert_eq!(*half_extents, [0.1, 0.2, 0.3]);
            }
            other => panic!("{other:?}"),
        }
        // The fallback for shapes other than planes and boxes, tried on the box's faces.
        let records = records_of_faces(&WallGeometry::cuboid(h), &pose, "abs");
        let [WallRecord::Mesh {
            vertices,
            triangles,
            ..
        }] = records.as_slice()
        else {
            panic!("{records:?}");
        };
        assert_eq!((vertices.len(), triangles.len()), (8, 12));
        for v in vertices {
            let local = pose.inverse_transform_point(Vector::from_array(*v));
            assert!((local.abs() - h).abs().max_element() < 1e-12, "{local:?}");
        }
    }

    #[test]
    fn bad_values_are_named() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/chute_brass_a.json");
        let built = Scene::load(Path::new(path)).unwrap().build().unwrap();
        let good = RunGeometry::of_world(&built.world);
        let mut g = good.clone();
        g.rods[3].radius = -1.0;
        assert!(check_geometry(&g)
            .unwrap_err()
            .starts_with("rods[3].radius = -1"));
        let mut g = good.clone();
        g.walls[1] = WallRecord::Plane {
            material: "abs".into(),
            point: [0.0; 3],
            normal: [0.0, 2.0, 0.0],
        };
        assert!(check_geometry(&g)
            .unwrap_err()
            .starts_with("walls[1].normal"));
        let mut g = good;
        g.walls.push(WallRecord::Mesh {
            material: "abs".into(),
            vertices: vec![[0.0; 3]; 2],
            triangles: vec![[0, 1, 2]],
        });
        let e = check_geometry(&g).unwrap_err();
        assert!(
            e.starts_with("walls[3].triangles[0]") && e.contains("index 2"),
            "{e}"
        );
    }
}
