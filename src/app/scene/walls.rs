//! The walls of a scene file: planes (the first stage's `point` and `normal`), boxes, STL
//! meshes and the generated containers of [`crate::wall::shapes`] (silo, quasi-2-D silo,
//! conical and wedge hoppers, drum), each one entry of `walls`, optionally placed by
//! `position` and `rotation` and moved by `motion`.
//!
//! ```json
//! "walls": [
//!   { "point": [0, 0, 0], "normal": [0, 0, 1], "material": "abs" },
//!   { "cuboid": { "half_extents": [0.01, 0.05, 0.002] }, "position": [0, 0, -0.002],
//!     "material": "abs",
//!     "motion": [ { "velocity": [0.5, 0, 0], "start": 0.3, "end": 0.4 } ] },
//!   { "stl": { "path": "hopper.stl", "scale": 0.001 }, "material": "abs" },
//!   { "quasi_2d_silo": { "width": 0.12, "depth": 0.008, "height": 0.4,
//!                        "orifice_width": 0.03 }, "material": "abs" },
//!   { "drum": { "radius": 0.1, "length": 0.05, "segments": 96 }, "rotation": [1.5708, 0, 0],
//!     "material": "abs", "motion": [ { "angular_velocity": [0, 0, 1.0] } ] }
//! ]
//! ```
//!
//! `rotation` is an axis-angle vector in radians (as the boxes of `insert[i].avoid`), applied
//! about the shape's own origin before `position` moves it. A moving wall turns about its
//! position (its origin), with the angular velocity in the world frame.

use super::{check_direction, check_finite_vec, num, vec3};
use crate::error::DemError;
use crate::material::MaterialId;
use crate::wall::shapes;
use crate::wall::{MeshSides, MotionPhase, WallBuilder, WallMesh, WallMotion};
use rapier3d_f64::math::{Pose, Vector};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One wall: exactly one shape (a plane by `point` and `normal`, or one of `cuboid`, `stl`,
/// `silo`, `quasi_2d_silo`, `conical_hopper`, `wedge_hopper`, `drum`), its material, and
/// optionally a pose and a motion.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    /// A plane: a point of it (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<[f64; 3]>,
    /// A plane: its normal, out of the wall towards the rods (any non-zero length).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal: Option<[f64; 3]>,
    /// A box.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cuboid: Option<CuboidSpec>,
    /// A triangle mesh from an STL file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stl: Option<StlSpec>,
    /// A flat-bottomed box silo ([`shapes::silo`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub silo: Option<SiloSpec>,
    /// A quasi-2-D silo with a slot ([`shapes::quasi_2d_silo`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quasi_2d_silo: Option<Quasi2dSiloSpec>,
    /// A conical hopper ([`shapes::conical_hopper`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub conical_hopper: Option<ConicalHopperSpec>,
    /// A wedge hopper ([`shapes::wedge_hopper`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wedge_hopper: Option<WedgeHopperSpec>,
    /// A drum ([`shapes::drum`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drum: Option<DrumSpec>,
    /// Where the shape's origin goes (m); not for a plane (give its `point`). Default: the
    /// origin.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position: Option<[f64; 3]>,
    /// Axis-angle rotation of the shape about its origin (rad); not for a plane. Default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation: Option<[f64; 3]>,
    /// Material name.
    pub material: String,
    /// Phases of motion (a kinematic wall); absent or empty: fixed.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub motion: Vec<MotionPhaseSpec>,
}

/// A box wall, centred on its `position`.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CuboidSpec {
    /// Half extents along the box's own axes (m), each > 0.
    pub half_extents: [f64; 3],
}

/// A mesh read from an STL file (ASCII or binary).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StlSpec {
    /// The file; a relative path is taken from the scene file's folder.
    pub path: String,
    /// Metres per file unit, > 0; default 1 (0.001 for a file in millimetres).
    #[serde(default = "one")]
    pub scale: f64,
    /// Whether rods touch the triangles' front sides only (consistent winding required);
    /// default false: both sides.
    #[serde(default)]
    pub one_sided: bool,
}

fn one() -> f64 {
    1.0
}

/// The opening of a silo's floor: the core's [`shapes::Orifice`], whose serde form scenes use.
pub use crate::wall::shapes::Orifice as OrificeSpec;

/// A box silo open at the top, its floor at z = 0 centred on the origin.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SiloSpec {
    /// Along x (m).
    pub width: f64,
    /// Along y (m).
    pub depth: f64,
    /// Along z (m).
    pub height: f64,
    /// The opening in the floor.
    pub orifice: OrificeSpec,
}

/// A quasi-2-D silo: a thin box silo with a slot across its depth.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Quasi2dSiloSpec {
    /// Along x (m).
    pub width: f64,
    /// Along y, a few rod diameters (m).
    pub depth: f64,
    /// Along z (m).
    pub height: f64,
    /// Width of the slot along x (m).
    pub orifice_width: f64,
}

/// A conical hopper about z, the outlet at z = 0.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ConicalHopperSpec {
    /// Diameter at the top (m).
    pub top_diameter: f64,
    /// Diameter of the outlet (m).
    pub outlet_diameter: f64,
    /// Height (m).
    pub height: f64,
    /// Flat panels around.
    pub segments: usize,
}

/// A wedge hopper: two inclined plates and two end walls, the outlet slot at z = 0.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WedgeHopperSpec {
    /// Opening at the top along x (m).
    pub top_width: f64,
    /// Outlet along x (m).
    pub outlet_width: f64,
    /// Height (m).
    pub height: f64,
    /// Along y (m).
    pub depth: f64,
}

/// A closed drum about y, centred on the origin.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DrumSpec {
    /// Radius (m).
    pub radius: f64,
    /// Length along y (m).
    pub length: f64,
    /// Flat panels around.
    pub segments: usize,
}

/// One phase of a wall's motion: constant velocities from `start` to `end`. Defaults:
/// velocities zero, `start` 0, `end` never.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct MotionPhaseSpec {
    /// Velocity of the wall's origin (m/s).
    #[serde(default)]
    pub velocity: [f64; 3],
    /// Angular velocity about the wall's origin, world frame (rad/s).
    #[serde(default)]
    pub angular_velocity: [f64; 3],
    /// Start (s).
    #[serde(default)]
    pub start: f64,
    /// End (s), > start; absent: never.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end: Option<f64>,
}

/// A plane of the scene as the overlap check sees it.
pub(crate) struct PlaneInfo {
    pub point: Vector,
    pub normal: Vector,
}

impl WallSpec {
    /// A fixed plane wall through `point` with outward `normal`.
    pub fn plane(point: [f64; 3], normal: [f64; 3], material: &str) -> Self {
        WallSpec {
            point: Some(point),
            normal: Some(normal),
            material: material.to_string(),
            ..Default::default()
        }
    }

    /// The names of the shape keys given.
    fn shapes_given(&self) -> Vec<&'static str> {
        let mut out = Vec::new();
        if self.point.is_some() || self.normal.is_some() {
            out.push("point/normal");
        }
        for (given, name) in [
            (self.cuboid.is_some(), "cuboid"),
            (self.stl.is_some(), "stl"),
            (self.silo.is_some(), "silo"),
            (self.quasi_2d_silo.is_some(), "quasi_2d_silo"),
            (self.conical_hopper.is_some(), "conical_hopper"),
            (self.wedge_hopper.is_some(), "wedge_hopper"),
            (self.drum.is_some(), "drum"),
        ] {
            if given {
                out.push(name);
            }
        }
        out
    }

    /// The checked wall; `what` names it (`walls[2]`), `base` is the folder relative STL
    /// paths are taken from. A plane also comes back as a [`PlaneInfo`] for the scene's
    /// start-up overlap check.
    pub(crate) fn builder(
        &self,
        what: &str,
        material: MaterialId,
        base: Option<&Path>,
    ) -> Result<(WallBuilder, Option<PlaneInfo>), DemError> {
        let given = self.shapes_given();
        if given.len() != 1 {
            return Err(DemError::invalid(
                what,
                if given.is_empty() {
                    "no shape".to_string()
                } else {
                    given.join(" and ")
                },
                "a wall has exactly one shape: a plane (point and normal), cuboid, stl, silo, \
                 quasi_2d_silo, conical_hopper, wedge_hopper or drum",
            ));
        }
        let (builder, plane) = if given[0] == "point/normal" {
            self.plane_builder(what, material)?
        } else {
            (self.shape_builder(what, material, base)?, None)
        };
        let builder = match self.motion(what)? {
            Some(m) => builder.moving(m),
            None => builder,
        };
        builder.validate(what)?;
        Ok((builder, plane))
    }

    fn plane_builder(
        &self,
        what: &str,
        material: MaterialId,
    ) -> Result<(WallBuilder, Option<PlaneInfo>), DemError> {
        let missing = |name: &str| {
            DemError::invalid(
                format!("{what}.{name}"),
                "(absent)",
                "a plane needs both point and normal",
            )
        };
        let point = self.point.ok_or_else(|| missing("point"))?;
        let normal = self.normal.ok_or_else(|| missing("normal"))?;
        check_finite_vec(&format!("{what}.point"), point)?;
        let normal = check_direction(&format!("{what}.normal"), normal)?;
        for (name, given) in [
            ("position", self.position.is_some()),
            ("rotation", self.rotation.is_some()),
        ] {
            if given {
                return Err(DemError::refused(
                    format!("{what}.{name}"),
                    "may not be given: a plane is placed by its point and normal",
                ));
            }
        }
        let point = vec3(point);
        Ok((
            WallBuilder::plane(point, normal, material),
            Some(PlaneInfo { point, normal }),
        ))
    }

    fn pose(&self, what: &str) -> Result<Pose, DemError> {
        let position = self.position.unwrap_or([0.0; 3]);
        check_finite_vec(&format!("{what}.position"), position)?;
        let rotation = self.rotation.unwrap_or([0.0; 3]);
        Ok(Pose::from_parts(
            vec3(position),
            super::check_rotation(&format!("{what}.rotation"), rotation)?,
        ))
    }

    fn shape_builder(
        &self,
        what: &str,
        material: MaterialId,
        base: Option<&Path>,
    ) -> Result<WallBuilder, DemError> {
        let pose = self.pose(what)?;
        if let Some(c) = &self.cuboid {
            for (i, axis) in ["x", "y", "z"].iter().enumerate() {
                let h = c.half_extents[i];
                if !(h > 0.0 && h.is_finite()) {
                    return Err(DemError::invalid(
                        format!("{what}.cuboid.half_extents.{axis}"),
                        num(h),
                        "must be a positive length in metres",
                    ));
                }
            }
            return Ok(WallBuilder::cuboid(vec3(c.half_extents), pose, material));
        }
        let (mesh, sides) = self.mesh(what, base)?;
        Ok(WallBuilder::mesh_with_sides(mesh, sides, material)?.pose(pose))
    }

    /// The mesh of an `stl` or generated shape; errors named under `what`.
    fn mesh(&self, what: &str, base: Option<&Path>) -> Result<(WallMesh, MeshSides), DemError> {
        if let Some(s) = &self.stl {
            if !(s.scale > 0.0 && s.scale.is_finite()) {
                return Err(DemError::invalid(
                    format!("{what}.stl.scale"),
                    num(s.scale),
                    "must be a positive number of metres per file unit",
                ));
            }
            let path = Path::new(&s.path);
            let full = match base {
                Some(b) if path.is_relative() => b.join(path),
                _ => path.to_path_buf(),
            };
            // the file's errors name the scene field that gave it
            let mesh = WallMesh::read_stl(&full, s.scale).map_err(|e| match e {
                DemError::File { reason, .. } => {
                    DemError::file(format!("{what}.stl.path = {}", s.path), reason)
                }
                other => other,
            })?;
            let sides = if s.one_sided {
                MeshSides::OneSided
            } else {
                MeshSides::TwoSided
            };
            return Ok((mesh, sides));
        }
        // the shape functions name their own fields; `renames` maps them to this file's keys
        let (mesh, renames): (_, &[(&str, &str)]) = if let Some(s) = &self.silo {
            (shapes::silo(s.width, s.depth, s.height, s.orifice), &[])
        } else if let Some(s) = &self.quasi_2d_silo {
            (
                shapes::quasi_2d_silo(s.width, s.depth, s.height, s.orifice_width),
                &[
                    ("silo.orifice.width", "quasi_2d_silo.orifice_width"),
                    ("silo.", "quasi_2d_silo."),
                ],
            )
        } else if let Some(s) = &self.conical_hopper {
            (
                shapes::conical_hopper(s.top_diameter, s.outlet_diameter, s.height, s.segments),
                &[
                    ("conical_hopper.top_width", "conical_hopper.top_diameter"),
                    (
                        "conical_hopper.outlet_width",
                        "conical_hopper.outlet_diameter",
                    ),
                ],
            )
        } else if let Some(s) = &self.wedge_hopper {
            (
                shapes::wedge_hopper(s.top_width, s.outlet_width, s.height, s.depth),
                &[],
            )
        } else if let Some(s) = &self.drum {
            (shapes::drum(s.radius, s.length, s.segments), &[])
        } else {
            unreachable!("shapes_given found exactly one shape")
        };
        let mesh = mesh.map_err(|e| prefix_error(e, what, renames))?;
        Ok((mesh, MeshSides::TwoSided))
    }

    /// The checked schedule, if any.
    fn motion(&self, what: &str) -> Result<Option<WallMotion>, DemError> {
        if self.motion.is_empty() {
            return Ok(None);
        }
        let field = format!("{what}.motion");
        for (i, p) in self.motion.iter().enumerate() {
            check_finite_vec(&format!("{field}[{i}].velocity"), p.velocity)?;
            check_finite_vec(
                &format!("{field}[{i}].angular_velocity"),
                p.angular_velocity,
            )?;
            if let Some(end) = p.end {
                if end.is_nan() {
                    return Err(DemError::invalid(
                        format!("{field}[{i}].end"),
                        num(end),
                        "must be a time in seconds",
                    ));
                }
            }
        }
        let phases = self
            .motion
            .iter()
            .map(|p| MotionPhase {
                linvel: vec3(p.velocity),
                angvel: vec3(p.angular_velocity),
                start: p.start,
                end: p.end.unwrap_or(f64::INFINITY),
            })
            .collect();
        WallMotion::new(phases, &field).map(Some)
    }
}

/// A shape function's error (`silo.width = ...`) named under the wall (`walls[2].silo.width`),
/// its field renamed by the first matching `(prefix, replacement)`.
fn prefix_error(e: DemError, what: &str, renames: &[(&str, &str)]) -> DemError {
    let rename = |field: String| {
        let field = renames
            .iter()
            .find(|(from, _)| field.starts_with(from))
            .map_or(field.clone(), |(from, to)| {
                format!("{to}{}", &field[from.len()..])
            });
        format!("{what}.{field}")
    };
    match e {
        DemError::Invalid {
            field,
            value,
            reason,
        } => DemError::Invalid {
            field: rename(field),
            value,
            reason,
        },
        DemError::Unknown {
            field,
            name,
            reason,
        } => DemError::Unknown {
            field: rename(field),
            name,
            reason,
        },
        other => other,
    }
}
