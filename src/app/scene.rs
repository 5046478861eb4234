//! Scene files: a whole simulation set-up (materials, pair properties, gravity, an inclined
//! chute, extra walls, rods, time step, duration, output intervals and DEM settings) as JSON,
//! read with serde_json into a [`Scene`], checked by [`Scene::validate`] and turned into a
//! ready [`RodWorld`] by [`Scene::build`].
//!
//! All quantities are SI: metres, seconds, kilograms, pascals, m/s, rad/s, m/s². Angles are
//! the one exception: the chute's inclination is given in degrees (`angle_deg`).
//!
//! Every error names the field, as a path into the file, and the value at fault, e.g.
//! `rods[3].radius = -0.001: must be a positive length in metres`,
//! `rods[1].material = "steel": unknown material (known: abs, brass)` or
//! `rods[4].position = [0.1, 0, 0.00198]: rods[2] and rods[4] interpenetrate by 0.800 mm
//! (tolerance 1e-6 m)`. Syntax errors, unknown fields and missing fields are serde_json's
//! own messages with line and column (and the file, for [`Scene::load`]).
//!
//! ## The chute frame
//! When `chute` is given the scene is written in the chute's frame: x runs down the slope, y
//! across it, z along the normal of the chute surface. The chute is the plane z = 0 (normal
//! +z); its optional side walls are the planes y = ±width/2 with normals pointing inwards.
//! Gravity then defaults to `9.81 (sin a, 0, -cos a)` m/s² for an inclination `a`. A rod
//! lying on the chute has its centre at z = r.
//!
//! ## Example
//! ```json
//! {
//!   "name": "brass chute, arrangement A",
//!   "materials": {
//!     "brass": "brass",
//!     "abs": "abs",
//!     "mine": { "young_modulus": 2e9, "poisson_ratio": 0.3, "density": 1200 }
//!   },
//!   "pairs": {
//!     "default": { "friction": 0.3, "restitution": 0.6 },
//!     "brass-abs": { "friction": 0.25, "restitution": 0.5 }
//!   },
//!   "gravity": [4.905, 0.0, -8.496],
//!   "chute": { "angle_deg": 30, "material": "abs", "length": 0.6, "width": 0.3, "side_walls": true },
//!   "walls": [ { "point": [0.6, 0, 0], "normal": [-1, 0, 0], "material": "abs" } ],
//!   "defaults": { "radius": 1.98e-3, "length": 117.04e-3, "material": "brass" },
//!   "rods": [
//!     { "position": [0.1, -0.05, 1.98e-3], "axis": [1, 0, 0] },
//!     { "position": [0.3, -0.07, 1.98e-3], "axis": [0, 1, 0], "fixed": true },
//!     { "radius": 2e-3, "length": 0.05, "material": "mine", "position": [0.1, 0.05, 2e-3],
//!       "axis": [0, 1, 0], "velocity": [0.2, 0, 0], "angular_velocity": [0, 0, 0] }
//!   ],
//!   "time_step": "auto",
//!   "impact_speed": 1.0,
//!   "duration": 0.5,
//!   "output": { "sample_interval": 0.005, "contact_interval": 0.01, "vtk_interval": 0.05 },
//!   "dem": { "line_law": { "fitted": { "max_line_load": 10.0 } }, "contact_end": "non_tensile" }
//! }
//! ```
//!
//! ```no_run
//! use rapier_rods::app::scene::Scene;
//! let scene = Scene::load(std::path::Path::new("scenes/chute_brass_a.json"))?;
//! let mut built = scene.build()?;
//! for w in &built.warnings {
//!     eprintln!("warning: {w}");
//! }
//! built.world.advance(scene.duration)?;
//! # Ok::<(), rapier_rods::app::scene::SceneError>(())
//! ```

mod bulk;
mod walls;

pub use bulk::PackingSpec;
pub use walls::{
    ConicalHopperSpec, CuboidSpec, DrumSpec, MotionPhaseSpec, OrificeSpec, Quasi2dSiloSpec,
    SiloSpec, StlSpec, WallSpec, WedgeHopperSpec,
};

use crate::app::bulk::BulkRun;
use crate::app::insert::{InsertSpec, PourSpec};
use crate::app::measure::MeasureSpec;
use crate::app::sink::SinkSpec;
use crate::contact::geometry::{rod_rod_contact, RodAxis};
use crate::contact::stiffness::DEFAULT_MAX_LINE_LOAD;
use crate::contact::{ContactEnd, LineLaw};
use crate::contact::{Junctions, TangentialModel};
use crate::error::DemError;
use crate::material::{Material, MaterialId, MaterialSet, PairProperties};
use crate::pipeline::{CandidateSource, DemSettings, RodHandle};
use crate::rod::{RodBuilder, RodShape};
use crate::wall::WallBuilder;
use crate::world::RodWorld;
use rapier3d_f64::math::Vector;
use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::{Deserialize, Serialize, Serializer};
use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

/// Largest initial overlap (m) accepted between two rods, or between a rod and the chute or a
/// wall. Rods meant to touch are placed at exactly touching distance (a rod on the chute at
/// z = r); this leaves room for the rounding of the decimal coordinates in a file, and is far
/// below any overlap that would give a visible kick at the first step (1 µm on the paper's
/// brass rods stores about 1e-7 J, against 1e-4 J of rolling energy after 1 cm of slope).
pub const INITIAL_OVERLAP_TOLERANCE: f64 = 1e-6;

/// Above this many steps (`duration / time_step`) [`Scene::build`] warns that the run will be
/// very long.
pub const MANY_STEPS: f64 = 1e9;

/// How far (a fraction of it) the time between samples may be from an output interval before
/// the run says so: an interval is rounded to a whole number of steps, which a step of a few
/// hundred per interval hides and rapier's 1/60 s step does not (0.025 s samples every
/// 0.033 s).
const INTERVAL_TOLERANCE: f64 = 0.1;

/// Standard gravity (m/s²) used for the chute's default gravity.
pub const STANDARD_GRAVITY: f64 = 9.81;

/// Errors of reading, checking or building a scene.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The JSON could not be parsed into a [`Scene`]: syntax, a missing or unknown field, a
    /// value of the wrong type or an unknown variant (serde_json's message, which names it).
    #[error("{}{message} at line {line} column {column}", path_prefix(.path))]
    Json {
        /// The file, if the scene was loaded from one.
        path: Option<PathBuf>,
        /// Line of the error (1-based).
        line: usize,
        /// Column of the error (1-based).
        column: usize,
        /// serde_json's message, without the position.
        message: String,
    },
    /// A value out of range, a dangling name, overlapping bodies or a refused time step; the
    /// message names the field and value.
    #[error(transparent)]
    Invalid(#[from] DemError),
    /// The file could not be read.
    #[error("cannot read {}: {source}", .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}

fn path_prefix(path: &Option<PathBuf>) -> String {
    match path {
        Some(p) => format!("{}: ", p.display()),
        None => String::new(),
    }
}

impl SceneError {
    /// serde_json's error, prefixed by the path of the field it is about (`rods[3].axis: `)
    /// when it is inside the scene.
    fn from_json((field, e): (String, serde_json::Error), path: Option<&Path>) -> Self {
        let (line, column) = (e.line(), e.column());
        let full = e.to_string();
        let suffix = format!(" at line {line} column {column}");
        let bare = full.strip_suffix(&suffix).unwrap_or(&full);
        // serde_path_to_error ends the path with "?" where it knows no field yet (a file cut
        // short after a comma): the path up to it is still known
        let field = field
            .strip_suffix('?')
            .map_or(field.as_str(), |f| f.trim_end_matches('.'));
        let message = match field {
            "" | "." => bare.to_string(),
            _ => format!("{field}: {bare}"),
        };
        SceneError::Json {
            path: path.map(Path::to_path_buf),
            line,
            column,
            message,
        }
    }
}

/// A map from names, refusing a name given twice: JSON allows it, and a map would keep the
/// last silently (`"brass": "brass", ..., "brass": "acrylic"` would run acrylic rods).
fn unique_keys<'de, D, V>(d: D) -> Result<BTreeMap<String, V>, D::Error>
where
    D: Deserializer<'de>,
    V: Deserialize<'de>,
{
    struct UniqueKeys<V>(std::marker::PhantomData<V>);
    impl<'de, V: Deserialize<'de>> Visitor<'de> for UniqueKeys<V> {
        type Value = BTreeMap<String, V>;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("a map from names")
        }
        fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
            let mut out = BTreeMap::new();
            while let Some(key) = map.next_key::<String>()? {
                if out.contains_key(&key) {
                    return Err(de::Error::custom(format!("\"{key}\" is given twice")));
                }
                let value = map.next_value()?;
                out.insert(key, value);
            }
            Ok(out)
        }
    }
    d.deserialize_map(UniqueKeys(std::marker::PhantomData))
}

/// A whole simulation set-up. See the [module documentation](self) for an example file.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// A free-text name for the run (optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The materials by name: a Table 1 preset name (`"acrylic"`, `"brass"`, `"abs"`) or
    /// explicit constants. Names must not be empty or contain `-` (pair keys join two names
    /// with `-`), each once.
    #[serde(deserialize_with = "unique_keys")]
    pub materials: BTreeMap<String, MaterialSpec>,
    /// Friction and restitution by pair of materials: the key `"default"` for every pair not
    /// listed, or `"a-b"` (two material names joined by `-`, in either order). Pairs not given
    /// and no `"default"`: [`PairProperties::default`] (μ = 0.3, e = 0.6). Each key once.
    #[serde(default, deserialize_with = "unique_keys")]
    pub pairs: BTreeMap<String, PairSpec>,
    /// Gravity (m/s²). Absent: `9.81 (sin a, 0, -cos a)` for a chute inclined by `a`, or
    /// `(0, 0, -9.81)` without a chute.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity: Option<[f64; 3]>,
    /// The inclined chute, if any; it fixes the frame (see the module documentation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chute: Option<ChuteSpec>,
    /// Extra walls: planes, boxes, STL meshes, generated silos, hoppers and drums, fixed or
    /// moving (see [`WallSpec`]).
    #[serde(default)]
    pub walls: Vec<WallSpec>,
    /// Radius, length and material for the rods that omit them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub defaults: Option<RodDefaults>,
    /// The rods listed one by one; at least one unless `insert`, `pour` or `packing.read`
    /// gives rods.
    #[serde(default)]
    pub rods: Vec<RodSpec>,
    /// Rods inserted at random at the start ([`InsertSpec`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub insert: Vec<InsertSpec>,
    /// Rods poured during the run ([`PourSpec`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub pour: Vec<PourSpec>,
    /// A packing CSV to start from, and whether to write the final packing.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub packing: Option<PackingSpec>,
    /// Regions that remove the rods entering them, with their count and mass over time.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sinks: Vec<SinkSpec>,
    /// Bulk measurements over regions, as time series ([`MeasureSpec`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub measure: Vec<MeasureSpec>,
    /// A factor on every material's Young's modulus (> 0; absent: 1): a reduced modulus for
    /// bulk flows, whose time step grows as E^(-2/5) (see [`bulk`](self#reduced-modulus)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub young_modulus_scale: Option<f64>,
    /// The time step: `"auto"` ([`RodWorld::use_auto_time_step`]) or a number of seconds
    /// ([`RodWorld::set_time_step`]: refused above the stability limit).
    pub time_step: TimeStep,
    /// Approach speed (m/s) at which Hertz contact durations are evaluated for the automatic
    /// step ([`RodWorld::set_impact_speed`]); absent: 1 m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub impact_speed: Option<f64>,
    /// Simulated time to run (s), > 0.
    pub duration: f64,
    /// Output intervals (s).
    #[serde(default)]
    pub output: OutputSpec,
    /// Settings of the contact model.
    #[serde(default)]
    pub dem: DemSpec,
    /// Guards against runs that blow up or never end: step cap, overlap warning and
    /// error, energy growth ([`crate::app::run::GuardSpec`]; absent: the defaults).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub guards: Option<crate::app::run::GuardSpec>,
}

/// A material: a preset name or explicit constants.
#[derive(Serialize, Clone, Debug, PartialEq)]
#[serde(untagged)]
pub enum MaterialSpec {
    /// A Table 1 preset by name: `"acrylic"`, `"brass"` or `"abs"` ([`Material::preset`]).
    Preset(String),
    /// Explicit constants.
    Custom(MaterialProps),
}

impl<'de> Deserialize<'de> for MaterialSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = MaterialSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(
                    "a material: a preset name (\"acrylic\", \"brass\", \"abs\") or \
                     {\"young_modulus\", \"poisson_ratio\", \"density\"}",
                )
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<MaterialSpec, E> {
                Ok(MaterialSpec::Preset(v.to_string()))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<MaterialSpec, A::Error> {
                MaterialProps::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(MaterialSpec::Custom)
            }
        }
        d.deserialize_any(V)
    }
}

/// Explicit elastic constants of a material.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MaterialProps {
    /// Young's modulus E (Pa), > 0.
    pub young_modulus: f64,
    /// Poisson's ratio ν (dimensionless), in (-1, 0.5).
    pub poisson_ratio: f64,
    /// Density ρ (kg/m³), > 0.
    pub density: f64,
}

impl From<MaterialProps> for Material {
    fn from(p: MaterialProps) -> Material {
        Material {
            young_modulus: p.young_modulus,
            poisson_ratio: p.poisson_ratio,
            density: p.density,
        }
    }
}

/// The contact properties of a pair of materials.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PairSpec {
    /// Coulomb friction coefficient μ (dimensionless), >= 0.
    pub friction: f64,
    /// Coefficient of restitution e (dimensionless), in (0, 1].
    pub restitution: f64,
    /// The tangential law: `"mindlin"` (default: a tangential spring with history, capped by
    /// Coulomb) or `"coulomb"` (the paper's eq 7).
    #[serde(default)]
    pub tangential: TangentialModel,
    /// Rolling friction coefficient μ_r about the rod's axis (Ai et al. 2011), >= 0;
    /// default 0 (none).
    #[serde(default)]
    pub rolling_friction: f64,
    /// Dashpot ratio η* of the rolling spring, in [0, 1]; default 0.3.
    #[serde(default = "default_rolling_damping")]
    pub rolling_damping: f64,
}

impl PairSpec {
    /// μ and e, with the other properties at their defaults.
    pub fn new(friction: f64, restitution: f64) -> Self {
        PairSpec {
            friction,
            restitution,
            tangential: TangentialModel::default(),
            rolling_friction: 0.0,
            rolling_damping: default_rolling_damping(),
        }
    }
}

fn default_rolling_damping() -> f64 {
    crate::contact::rolling::DEFAULT_ROLLING_DAMPING
}

impl From<PairSpec> for PairProperties {
    fn from(p: PairSpec) -> PairProperties {
        PairProperties {
            friction: p.friction,
            restitution: p.restitution,
            tangential: p.tangential,
            rolling_friction: p.rolling_friction,
            rolling_damping: p.rolling_damping,
        }
    }
}

/// The inclined chute: the plane z = 0 of the scene's frame, x down the slope.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ChuteSpec {
    /// Inclination of the chute from the horizontal (degrees), in [0, 90).
    pub angle_deg: f64,
    /// Material of the chute surface and its side walls.
    pub material: String,
    /// Extent down the slope (m), > 0: the chute runs from x = 0 to x = length. Rods must
    /// start with their centre on it; the plane itself is unbounded.
    pub length: f64,
    /// Extent across the slope (m), > 0: from y = -width/2 to y = +width/2. Rods must start
    /// with their centre within it.
    pub width: f64,
    /// Whether to add the side walls y = ±width/2 (normals inward). Default false.
    #[serde(default)]
    pub side_walls: bool,
}

/// The chute of a built scene, for plotting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChuteInfo {
    /// Inclination (degrees).
    pub angle_deg: f64,
    /// Extent down the slope (m), from x = 0.
    pub length: f64,
    /// Extent across the slope (m), centred on y = 0.
    pub width: f64,
}

/// Values for the rods that omit them.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct RodDefaults {
    /// Radius r of the cylinder and caps (m), > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Length L of the cylindrical part (m), caps excluded, >= 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    /// Material name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<String>,
}

/// One rod (a spherocylinder).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RodSpec {
    /// Radius r of the cylinder and caps (m), > 0; absent: `defaults.radius`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Length L of the cylindrical part (m), caps excluded, >= 0; absent: `defaults.length`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    /// Material name; absent: `defaults.material`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<String>,
    /// Position of the centre (m).
    pub position: [f64; 3],
    /// Direction of the axis (any non-zero length; normalised); absent: `[1, 0, 0]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<[f64; 3]>,
    /// Initial velocity of the centre (m/s); absent: zero. Must be zero for a fixed rod.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<[f64; 3]>,
    /// Initial angular velocity (rad/s, world frame); absent: zero. Must be zero for a fixed
    /// rod.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angular_velocity: Option<[f64; 3]>,
    /// Whether the rod is fixed in place; absent: false.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fixed: Option<bool>,
}

impl RodSpec {
    /// A free rod at `position` (m) with every optional field absent.
    pub fn at(position: [f64; 3]) -> Self {
        RodSpec {
            radius: None,
            length: None,
            material: None,
            position,
            axis: None,
            velocity: None,
            angular_velocity: None,
            fixed: None,
        }
    }
}

/// The time step: automatic or in seconds. In JSON: `"auto"` or a number.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TimeStep {
    /// The automatic step of [`RodWorld::use_auto_time_step`].
    Auto,
    /// A step in seconds, > 0 and within the stability limit.
    Seconds(f64),
}

impl Serialize for TimeStep {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match *self {
            TimeStep::Auto => s.serialize_str("auto"),
            TimeStep::Seconds(dt) => s.serialize_f64(dt),
        }
    }
}

impl<'de> Deserialize<'de> for TimeStep {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = TimeStep;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("time_step: \"auto\" or a number of seconds")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<TimeStep, E> {
                if v == "auto" {
                    Ok(TimeStep::Auto)
                } else {
                    Err(E::invalid_value(de::Unexpected::Str(v), &self))
                }
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<TimeStep, E> {
                Ok(TimeStep::Seconds(v))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<TimeStep, E> {
                Ok(TimeStep::Seconds(v as f64))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<TimeStep, E> {
                Ok(TimeStep::Seconds(v as f64))
            }
        }
        d.deserialize_any(V)
    }
}

/// Output intervals (s), each > 0. Not used by [`Scene::build`]: for the program that runs
/// the scene.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Interval between trajectory samples (s); default 0.005.
    #[serde(default = "default_sample_interval")]
    pub sample_interval: f64,
    /// Interval between contact samples (s); default 0.01.
    #[serde(default = "default_contact_interval")]
    pub contact_interval: f64,
    /// Interval between VTK frames (s); default 0.05.
    #[serde(default = "default_vtk_interval")]
    pub vtk_interval: f64,
    /// Whether to keep the impact log (`impacts.csv`: every contact, fed every step);
    /// default true. Large bulk runs may turn it off: it costs a look-up per contact per step.
    #[serde(default = "default_true")]
    pub impacts: bool,
    /// Whether to write the contact network beside the VTK frames (`vtk/network_*.vtp`);
    /// default true.
    #[serde(default = "default_true")]
    pub network: bool,
}

fn default_true() -> bool {
    true
}

fn default_sample_interval() -> f64 {
    0.005
}
fn default_contact_interval() -> f64 {
    0.01
}
fn default_vtk_interval() -> f64 {
    0.05
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec {
            sample_interval: default_sample_interval(),
            contact_interval: default_contact_interval(),
            vtk_interval: default_vtk_interval(),
            impacts: true,
            network: true,
        }
    }
}

/// How line contacts turn eqs 4 / 13 into a force ([`LineLaw`]). In JSON:
/// `{"fitted": {"max_line_load": 10.0}}` or `"exact"`.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum LineLawSpec {
    /// The paper's fitted linear spring ([`LineLaw::Fitted`]).
    Fitted {
        /// Upper end of the fitted line-load range (N/m), > 0.
        max_line_load: f64,
    },
    /// The exact inverse of eq 4 / eq 13 ([`LineLaw::Exact`]).
    Exact,
}

impl Default for LineLawSpec {
    /// Fitted up to [`DEFAULT_MAX_LINE_LOAD`] (10 N/m), as [`LineLaw::default`].
    fn default() -> Self {
        LineLawSpec::Fitted {
            max_line_load: DEFAULT_MAX_LINE_LOAD,
        }
    }
}

impl From<LineLawSpec> for LineLaw {
    fn from(l: LineLawSpec) -> LineLaw {
        match l {
            LineLawSpec::Fitted { max_line_load } => LineLaw::Fitted { max_line_load },
            LineLawSpec::Exact => LineLaw::Exact,
        }
    }
}

/// Settings of the contact model ([`DemSettings`]).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct DemSpec {
    /// The line-contact law; default fitted up to 10 N/m.
    #[serde(default)]
    pub line_law: LineLawSpec,
    /// `"non_tensile"` (default: the normal force never pulls) or `"tensile"` (eq 6 as
    /// printed).
    #[serde(default)]
    pub contact_end: ContactEnd,
    /// How the point patterns meet: `"blended"` (default: the laws blended over the contact
    /// patch where the closest point crosses from a cylinder onto a cap, no force jump) or
    /// `"paper"` (the paper's switches, with the jumps of its own laws).
    #[serde(default)]
    pub junctions: Junctions,
    /// Where candidate pairs come from: `"neighbor_list"` (default) or `"narrow_phase"`
    /// (rapier's pair list, the first stage's path, for comparison).
    #[serde(default)]
    pub candidates: CandidateSource,
    /// Skin of the neighbour list (m), > 0; absent: a quarter of the smallest rod radius.
    #[serde(default, alias = "margin", skip_serializing_if = "Option::is_none")]
    pub skin: Option<f64>,
    /// Listed pairs from which the contact stage runs on all cores (a build with the feature
    /// `parallel` only; the results are the same bits); absent: 4096.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parallel_pairs: Option<usize>,
}

impl From<DemSpec> for DemSettings {
    fn from(d: DemSpec) -> DemSettings {
        DemSettings {
            line_law: d.line_law.into(),
            contact_end: d.contact_end,
            junctions: d.junctions,
            candidates: d.candidates,
            skin: d.skin,
            parallel_pairs: d
                .parallel_pairs
                .unwrap_or(crate::pipeline::DEFAULT_PARALLEL_PAIRS),
        }
    }
}

/// A scene made into a world, ready to step.
pub struct BuiltScene {
    /// The world: gravity, walls, rods and time step set.
    pub world: RodWorld,
    /// The rods, in the order of the file's `rods`, then the packing's, then those of each
    /// insertion (poured rods come later and are not listed).
    pub rods: Vec<RodHandle>,
    /// Whether each rod is fixed, in the same order.
    pub fixed: Vec<bool>,
    /// The time step in use (s).
    pub time_step: f64,
    /// Non-fatal remarks (a step longer than the automatic one, output intervals shorter than
    /// the step, ...).
    pub warnings: Vec<String>,
    /// The chute, if the scene has one.
    pub chute: Option<ChuteInfo>,
    /// The per-step actions of the bulk keys: pours, sinks, measurements, final packing.
    pub bulk: BulkRun,
}

impl fmt::Debug for BuiltScene {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("BuiltScene")
            .field("rods", &self.rods)
            .field("fixed", &self.fixed)
            .field("time_step", &self.time_step)
            .field("warnings", &self.warnings)
            .field("chute", &self.chute)
            .finish_non_exhaustive()
    }
}

/// A rod with every default resolved and every value checked.
struct ResolvedRod {
    shape: RodShape,
    material: MaterialId,
    position: Vector,
    axis: Vector,
    velocity: Vector,
    angular_velocity: Vector,
    fixed: bool,
}

/// A plane of the scene: a description for errors, a point, the unit normal, the material.
struct Plane {
    what: String,
    point: Vector,
    normal: Vector,
    material: MaterialId,
}

/// A number as written in a message: plain decimals in the usual range, else exponent form
/// (`1e300`, not three hundred digits).
fn num(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&x.abs()) {
        x.to_string()
    } else {
        format!("{x:e}")
    }
}

fn fmt_vec(v: [f64; 3]) -> String {
    format!("[{}, {}, {}]", num(v[0]), num(v[1]), num(v[2]))
}

/// A depth of overlap: in mm below a metre, else in m.
fn depth(d: f64) -> String {
    if d < 1.0 {
        format!("{:.3} mm", d * 1e3)
    } else {
        format!("{} m", num(d))
    }
}

fn vec3(v: [f64; 3]) -> Vector {
    Vector::new(v[0], v[1], v[2])
}

fn check_finite_vec(field: &str, v: [f64; 3]) -> Result<(), DemError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(DemError::invalid(field, fmt_vec(v), "must be finite"))
    }
}

fn check_direction(field: &str, v: [f64; 3]) -> Result<Vector, DemError> {
    check_finite_vec(field, v)?;
    let u = vec3(v);
    let len = u.length();
    if len == 0.0 {
        return Err(DemError::invalid(field, fmt_vec(v), "must be non-zero"));
    }
    if !len.is_finite() {
        return Err(DemError::invalid(
            field,
            fmt_vec(v),
            "is too long to normalise",
        ));
    }
    Ok(u / len)
}

/// The largest rotation angle (rad) a scene may give: the half angle's sine and cosine keep
/// the orientation to 1e-10 rad up to there (the spacing of doubles near 1e6), and a vector
/// much longer overflows into no rotation at all.
pub(crate) const MAX_ROTATION_ANGLE: f64 = 1e6;

/// An axis-angle rotation vector (rad, its length the angle) as a rotation; refused when not
/// finite or longer than [`MAX_ROTATION_ANGLE`].
pub(crate) fn check_rotation(
    field: &str,
    v: [f64; 3],
) -> Result<rapier3d_f64::math::Rotation, DemError> {
    check_finite_vec(field, v)?;
    let angle = vec3(v).length();
    if angle.is_nan() || angle > MAX_ROTATION_ANGLE {
        return Err(DemError::invalid(
            field,
            fmt_vec(v),
            &format!(
                "is a turn of {angle:e} rad: at most {MAX_ROTATION_ANGLE:e} (a whole turn is 6.28)"
            ),
        ));
    }
    Ok(rapier3d_f64::math::Rotation::from_scaled_axis(vec3(v)))
}

/// The longest scene name (characters): a title, not a document.
pub const MAX_NAME_CHARS: usize = 1000;

fn check_positive(field: &str, v: f64, reason: &str) -> Result<(), DemError> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(DemError::invalid(field, num(v), reason))
    }
}

/// The error for a text that is not a JSON object (serde reads a struct from an array too,
/// and would name its elements' types), or `None`.
fn not_an_object(text: &str, path: Option<&Path>) -> Option<SceneError> {
    let start = text.len() - text.trim_start().len();
    let first = text[start..].chars().next().filter(|&c| c != '{')?;
    let before = &text[..start];
    let line = before.matches('\n').count() + 1;
    let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    Some(SceneError::Json {
        path: path.map(Path::to_path_buf),
        line,
        column,
        message: format!(
            "a scene is a JSON object ({{ ... }}), not a text starting with {first:?}"
        ),
    })
}

/// A scene from JSON text (from the file `path`, if any); an error names the field it is
/// about, and the file.
fn parse(text: &str, path: Option<&Path>) -> Result<Scene, SceneError> {
    if let Some(e) = not_an_object(text, path) {
        return Err(e);
    }
    let mut de = serde_json::Deserializer::from_str(text);
    let scene = serde_path_to_error::deserialize(&mut de)
        .map_err(|e| SceneError::from_json((e.path().to_string(), e.into_inner()), path))?;
    de.end()
        .map_err(|e| SceneError::from_json((String::new(), e), path))?;
    Ok(scene)
}

impl Scene {
    /// Parses a scene from JSON text. Only syntax, types and field names are checked here:
    /// call [`Scene::validate`] or [`Scene::build`] for the values.
    pub fn from_json(text: &str) -> Result<Scene, SceneError> {
        parse(text, None)
    }

    /// Reads and parses a scene file; errors name the file.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let scene = parse(&text, Some(path))?;
        Ok(scene.with_paths_from(path.parent().unwrap_or(Path::new(""))))
    }

    /// The scene with every relative file path in it (`walls[i].stl.path`, `packing.read`)
    /// taken from `dir` (as [`Scene::load`] does with the scene file's folder).
    pub fn with_paths_from(mut self, dir: &Path) -> Scene {
        let fix = |p: &mut String| {
            let path = Path::new(p.as_str());
            if path.is_relative() {
                *p = dir.join(path).to_string_lossy().into_owned();
            }
        };
        for w in &mut self.walls {
            if let Some(stl) = &mut w.stl {
                fix(&mut stl.path);
            }
        }
        if let Some(read) = self.packing.as_mut().and_then(|p| p.read.as_mut()) {
            fix(read);
        }
        self
    }

    /// The scene as pretty-printed JSON, which [`Scene::from_json`] reads back to an equal
    /// scene. (Non-finite numbers, which JSON cannot hold, are written as `null`.)
    pub fn to_json_pretty(&self) -> String {
        // Cannot fail: every map key is a string and no Serialize impl here returns an error.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Gravity (m/s²): the given one, else the chute's default, else `(0, 0, -9.81)`.
    pub fn effective_gravity(&self) -> [f64; 3] {
        if let Some(g) = self.gravity {
            return g;
        }
        match &self.chute {
            Some(c) => {
                let a = c.angle_deg.to_radians();
                [STANDARD_GRAVITY * a.sin(), 0.0, -STANDARD_GRAVITY * a.cos()]
            }
            None => [0.0, 0.0, -STANDARD_GRAVITY],
        }
    }

    /// Checks every value: ranges, names, initial overlaps and the time step (this builds
    /// the world once, since the stability limit depends on the bodies in it).
    pub fn validate(&self) -> Result<(), SceneError> {
        self.build().map(drop)
    }

    /// Builds the world: materials and pairs, gravity, the chute and walls, the rods, then
    /// the time step (automatic or given). Its warnings include the remarks on a run of the
    /// scene's duration at that step: output intervals or the duration shorter than the step,
    /// an interval far from a whole number of steps, a very long run.
    pub fn build(&self) -> Result<BuiltScene, SceneError> {
        let mut built = self.build_world()?;
        let remarks = self.step_warnings(self.duration, built.time_step, "the time step");
        built.warnings.extend(remarks);
        Ok(built)
    }

    /// [`Scene::build`] without the remarks on the step, for a run that makes its own (its
    /// step may be rapier's, its duration an option's).
    pub(crate) fn build_world(&self) -> Result<BuiltScene, SceneError> {
        let mut warnings = Vec::new();
        if let Some(name) = &self.name {
            let chars = name.chars().count();
            if chars > MAX_NAME_CHARS {
                // it heads every plot and the progress bar: drawing megabytes of title text
                // takes minutes
                return Err(DemError::invalid(
                    "name",
                    format!("({chars} characters)"),
                    &format!("is too long: at most {MAX_NAME_CHARS} characters"),
                )
                .into());
            }
        }
        let materials = self.material_set()?;
        let known = || materials_list(&self.materials);
        let material_id = |field: &str, name: &str| -> Result<MaterialId, DemError> {
            materials.id(name).ok_or_else(|| {
                DemError::unknown(
                    field,
                    name,
                    &format!("unknown material (known: {})", known()),
                )
            })
        };

        check_positive(
            "duration",
            self.duration,
            "must be a positive number of seconds",
        )?;
        let out = &self.output;
        for (field, v) in [
            ("output.sample_interval", out.sample_interval),
            ("output.contact_interval", out.contact_interval),
            ("output.vtk_interval", out.vtk_interval),
        ] {
            check_positive(field, v, "must be a positive number of seconds")?;
        }
        let (planes, walls) = self.planes(&material_id)?;
        let gravity = self.effective_gravity();
        check_finite_vec("gravity", gravity)?;
        if let Some(v) = self.impact_speed {
            check_positive("impact_speed", v, "must be a positive speed in m/s")?;
        }
        if let LineLawSpec::Fitted { max_line_load } = self.dem.line_law {
            check_positive(
                "dem.line_law.fitted.max_line_load",
                max_line_load,
                "must be a positive line load in N/m",
            )?;
        }
        if let Some(m) = self.dem.skin {
            // the scene may have written it under its alias, which serde does not tell
            check_positive(
                "dem.skin (alias dem.margin)",
                m,
                "must be a positive length in metres",
            )?;
        }

        let rods = self.resolve_rods(&material_id)?;
        self.check_overlaps(&rods, &planes)?;

        let mut world = RodWorld::with_settings(materials.clone(), self.dem.into())?;
        world.set_gravity(vec3(gravity))?;
        if let Some(c) = &self.chute {
            // the chute's surface bounds the fall of the step's reference impact speed
            let h = 0.5 * c.width;
            world.set_region(Vector::new(0.0, -h, 0.0), Vector::new(c.length, h, 0.0))?;
        }
        if let Some(v) = self.impact_speed {
            world.set_impact_speed(v)?;
        }
        let wall_planes = self.walls.iter().filter(|w| w.point.is_some()).count();
        for p in &planes[..planes.len() - wall_planes] {
            world.insert_wall(WallBuilder::plane(p.point, p.normal, p.material))?;
        }
        for w in walls {
            world.insert_wall(w)?;
        }
        self.check_wall_overlaps(&rods, &world, planes.len() - wall_planes)?;
        let mut handles = Vec::with_capacity(rods.len());
        for r in &rods {
            let b = RodBuilder::new(r.shape.radius, r.shape.length, r.material)
                .translation(r.position)
                .axis(r.axis)
                .linvel(r.velocity)
                .angvel(r.angular_velocity)
                .fixed(r.fixed);
            handles.push(world.insert_rod(b)?);
        }
        let mut fixed: Vec<bool> = rods.iter().map(|r| r.fixed).collect();
        let added = self.insert_bulk_rods(&mut world)?;
        handles.extend(added.handles);
        fixed.extend(added.fixed);
        let bulk = self.bulk_run(&materials, &mut world)?;
        let time_step = match self.time_step {
            TimeStep::Auto => world.use_auto_time_step()?,
            TimeStep::Seconds(dt) => {
                if let Some(w) = world.set_time_step(dt)? {
                    warnings.push(format!("time_step = {dt}: {w}"));
                }
                dt
            }
        };
        Ok(BuiltScene {
            world,
            rods: handles,
            fixed,
            time_step,
            warnings,
            chute: self.chute.as_ref().map(|c| ChuteInfo {
                angle_deg: c.angle_deg,
                length: c.length,
                width: c.width,
            }),
            bulk,
        })
    }

    /// The remarks on a run of `duration` (s) at `time_step` (s), named `step_name` in them:
    /// each output interval and the duration shorter than the step (a sample every step, one
    /// whole step), and a run of more than [`MANY_STEPS`] steps.
    pub(crate) fn step_warnings(
        &self,
        duration: f64,
        time_step: f64,
        step_name: &str,
    ) -> Vec<String> {
        let out = &self.output;
        let intervals = [
            ("output.sample_interval", out.sample_interval),
            ("output.contact_interval", out.contact_interval),
            ("output.vtk_interval", out.vtk_interval),
        ];
        let mut warnings: Vec<String> = intervals
            .iter()
            .filter_map(|&(field, v)| {
                // a run samples every whole number of steps nearest the interval, at least one
                let steps = (v / time_step).round().max(1.0);
                let sampled = steps * time_step;
                if v < time_step {
                    Some(format!(
                        "{field} = {} is shorter than {step_name} {time_step:.3e} s: a sample \
                         every step",
                        num(v)
                    ))
                } else if (sampled - v).abs() > INTERVAL_TOLERANCE * v {
                    Some(format!(
                        "{field} = {} is not near a whole number of {step_name}s \
                         ({time_step:.3e} s): a sample every {steps} steps, {sampled:.3e} s",
                        num(v)
                    ))
                } else {
                    None
                }
            })
            .collect();
        let steps = duration / time_step;
        if steps > MANY_STEPS {
            warnings.push(format!(
                "duration / time_step = {steps:.3e} steps: the run will be very long"
            ));
        }
        if duration < time_step {
            warnings.push(format!(
                "duration = {} is shorter than {step_name} {time_step:.3e} s: the run takes \
                 one step, to t = {time_step:.3e} s",
                num(duration)
            ));
        }
        warnings
    }

    /// The materials and pair table, checked.
    fn material_set(&self) -> Result<MaterialSet, DemError> {
        let mut set = MaterialSet::new();
        for (name, spec) in &self.materials {
            if name.is_empty() || name.contains('-') {
                return Err(DemError::unknown(
                    "materials",
                    name.as_str(),
                    "a material name must be non-empty and without '-' (pair keys join two \
                     names with '-')",
                ));
            }
            let field = format!("materials.{name}");
            let material = match spec {
                MaterialSpec::Preset(p) => Material::preset(p).ok_or_else(|| {
                    DemError::unknown(
                        field.as_str(),
                        p.as_str(),
                        "unknown preset (known: acrylic, brass, abs; or give \
                         {\"young_modulus\", \"poisson_ratio\", \"density\"})",
                    )
                })?,
                MaterialSpec::Custom(props) => (*props).into(),
            };
            material.validate(&field)?;
            let material = Material {
                young_modulus: material.young_modulus * self.modulus_scale()?,
                ..material
            };
            set.insert(name, material)?;
        }
        if set.is_empty() {
            return Err(DemError::invalid(
                "materials",
                "{}",
                "a scene needs at least one material",
            ));
        }
        let mut seen: BTreeMap<(String, String), &str> = BTreeMap::new();
        for (key, spec) in &self.pairs {
            let props: PairProperties = (*spec).into();
            props.validate(&format!("pairs.{key}"))?;
            if key == "default" {
                set.set_default_pair(props)?;
                continue;
            }
            let ids = key
                .split_once('-')
                .and_then(|(a, b)| Some((set.id(a)?, set.id(b)?, a, b)));
            let Some((ia, ib, a, b)) = ids else {
                return Err(DemError::unknown(
                    "pairs",
                    key.as_str(),
                    &format!(
                        "a pair key is \"default\" or two known materials joined by '-' \
                         (known: {})",
                        materials_list(&self.materials)
                    ),
                ));
            };
            let norm = if a <= b {
                (a.to_string(), b.to_string())
            } else {
                (b.to_string(), a.to_string())
            };
            if let Some(other) = seen.insert(norm, key) {
                return Err(DemError::unknown(
                    "pairs",
                    key.as_str(),
                    &format!("the same pair as \"{other}\""),
                ));
            }
            set.set_pair(ia, ib, props)?;
        }
        Ok(set)
    }

    /// The chute, its side walls and the extra walls, checked.
    /// The chute and its side walls, and the builders of `walls`; every plane among them is
    /// in the first list too, for the start-up overlap check.
    fn planes(
        &self,
        material_id: &dyn Fn(&str, &str) -> Result<MaterialId, DemError>,
    ) -> Result<(Vec<Plane>, Vec<WallBuilder>), DemError> {
        let mut planes = Vec::new();
        if let Some(c) = &self.chute {
            if !(c.angle_deg >= 0.0 && c.angle_deg < 90.0) {
                return Err(DemError::invalid(
                    "chute.angle_deg",
                    num(c.angle_deg),
                    "must lie in [0, 90) degrees",
                ));
            }
            check_positive(
                "chute.length",
                c.length,
                "must be a positive length in metres",
            )?;
            check_positive(
                "chute.width",
                c.width,
                "must be a positive length in metres",
            )?;
            let material = material_id("chute.material", &c.material)?;
            planes.push(Plane {
                what: "the chute (plane z = 0)".into(),
                point: Vector::ZERO,
                normal: Vector::Z,
                material,
            });
            if c.side_walls {
                let h = 0.5 * c.width;
                for (y, n) in [(-h, 1.0), (h, -1.0)] {
                    planes.push(Plane {
                        what: format!("the chute's side wall y = {} m", num(y)),
                        point: Vector::new(0.0, y, 0.0),
                        normal: Vector::new(0.0, n, 0.0),
                        material,
                    });
                }
            }
        }
        let mut builders = Vec::with_capacity(self.walls.len());
        for (i, w) in self.walls.iter().enumerate() {
            let field = format!("walls[{i}]");
            let material = material_id(&format!("{field}.material"), &w.material)?;
            let (builder, plane) = w.builder(&field, material, None)?;
            if let Some(p) = plane {
                planes.push(Plane {
                    what: field,
                    point: p.point,
                    normal: p.normal,
                    material,
                });
            }
            builders.push(builder);
        }
        Ok((planes, builders))
    }

    /// The rods with their defaults filled in, checked one by one.
    fn resolve_rods(
        &self,
        material_id: &dyn Fn(&str, &str) -> Result<MaterialId, DemError>,
    ) -> Result<Vec<ResolvedRod>, DemError> {
        let defaults = self.defaults.clone().unwrap_or_default();
        if let Some(r) = defaults.radius {
            check_positive("defaults.radius", r, "must be a positive length in metres")?;
        }
        if let Some(l) = defaults.length {
            if !(l >= 0.0 && l.is_finite()) {
                return Err(DemError::invalid(
                    "defaults.length",
                    num(l),
                    "must be a length >= 0 in metres",
                ));
            }
        }
        if let Some(m) = &defaults.material {
            material_id("defaults.material", m)?;
        }
        if self.rods.is_empty() && !self.has_bulk_rods() {
            return Err(DemError::invalid(
                "rods",
                "[]",
                "a scene needs at least one rod (in rods, insert, pour or packing.read)",
            ));
        }
        let mut out = Vec::with_capacity(self.rods.len());
        for (i, rod) in self.rods.iter().enumerate() {
            let what = format!("rods[{i}]");
            let missing = |name: &str| {
                DemError::invalid(
                    format!("{what}.{name}"),
                    "(absent)",
                    &format!("give it in the rod or as defaults.{name}"),
                )
            };
            let radius = rod
                .radius
                .or(defaults.radius)
                .ok_or_else(|| missing("radius"))?;
            let length = rod
                .length
                .or(defaults.length)
                .ok_or_else(|| missing("length"))?;
            let material = rod
                .material
                .clone()
                .or_else(|| defaults.material.clone())
                .ok_or_else(|| missing("material"))?;
            let shape = RodShape { radius, length };
            shape.validate(&what)?;
            let material = material_id(&format!("{what}.material"), &material)?;
            check_finite_vec(&format!("{what}.position"), rod.position)?;
            let axis =
                check_direction(&format!("{what}.axis"), rod.axis.unwrap_or([1.0, 0.0, 0.0]))?;
            let velocity = rod.velocity.unwrap_or([0.0; 3]);
            let angular_velocity = rod.angular_velocity.unwrap_or([0.0; 3]);
            check_finite_vec(&format!("{what}.velocity"), velocity)?;
            check_finite_vec(&format!("{what}.angular_velocity"), angular_velocity)?;
            let fixed = rod.fixed.unwrap_or(false);
            if fixed {
                for (name, v) in [
                    ("velocity", velocity),
                    ("angular_velocity", angular_velocity),
                ] {
                    if v != [0.0; 3] {
                        return Err(DemError::invalid(
                            format!("{what}.{name}"),
                            fmt_vec(v),
                            "a fixed rod must not move (give zero or leave it out)",
                        ));
                    }
                }
            }
            if let Some(c) = &self.chute {
                let [x, y, _] = rod.position;
                if !(0.0..=c.length).contains(&x) || y.abs() > 0.5 * c.width {
                    return Err(DemError::invalid(
                        format!("{what}.position"),
                        fmt_vec(rod.position),
                        &format!(
                            "the rod's centre must start on the chute: 0 <= x <= {} m \
                             (chute.length), |y| <= {} m (chute.width / 2)",
                            num(c.length),
                            num(0.5 * c.width)
                        ),
                    ));
                }
            }
            out.push(ResolvedRod {
                shape,
                material,
                position: vec3(rod.position),
                axis,
                velocity: vec3(velocity),
                angular_velocity: vec3(angular_velocity),
                fixed,
            });
        }
        Ok(out)
    }

    /// No listed rod may start inside a box or mesh wall by more than
    /// [`INITIAL_OVERLAP_TOLERANCE`] (planes are checked by [`Scene::check_overlaps`]).
    /// `first` is the world index of `walls[0]` (the chute's planes come first).
    fn check_wall_overlaps(
        &self,
        rods: &[ResolvedRod],
        world: &RodWorld,
        first: usize,
    ) -> Result<(), DemError> {
        let obstacles = crate::app::insert::world_obstacles(world);
        for (i, r) in rods.iter().enumerate() {
            let axis = RodAxis {
                center: r.position,
                axis: r.axis,
                half_length: 0.5 * r.shape.length,
                radius: r.shape.radius,
            };
            let inside = obstacles.iter().position(|o| {
                !matches!(o, crate::app::insert::Obstacle::Plane { .. })
                    && !o.is_clear(&axis, -INITIAL_OVERLAP_TOLERANCE)
            });
            if let Some(k) = inside {
                return Err(DemError::invalid(
                    format!("rods[{i}].position"),
                    fmt_vec(self.rods[i].position),
                    &format!(
                        "rods[{i}] penetrates walls[{}] by more than \
                         {INITIAL_OVERLAP_TOLERANCE:e} m",
                        k.saturating_sub(first)
                    ),
                ));
            }
        }
        Ok(())
    }

    /// No rod may start overlapping another rod, the chute or a wall by more than
    /// [`INITIAL_OVERLAP_TOLERANCE`].
    fn check_overlaps(&self, rods: &[ResolvedRod], planes: &[Plane]) -> Result<(), DemError> {
        let axes: Vec<RodAxis> = rods
            .iter()
            .map(|r| RodAxis {
                center: r.position,
                axis: r.axis,
                half_length: 0.5 * r.shape.length,
                radius: r.shape.radius,
            })
            .collect();
        let tolerance = format!("(tolerance {INITIAL_OVERLAP_TOLERANCE:e} m)");
        for (i, a) in axes.iter().enumerate() {
            for p in planes {
                // The deepest point of a spherocylinder is a cap's: r below the lower end.
                let h = a.half_length * a.axis.dot(p.normal).abs();
                let overlap = a.radius - ((a.center - p.point).dot(p.normal) - h);
                if overlap > INITIAL_OVERLAP_TOLERANCE {
                    return Err(DemError::invalid(
                        format!("rods[{i}].position"),
                        fmt_vec(self.rods[i].position),
                        &format!(
                            "rods[{i}] penetrates {} by {} {tolerance}",
                            p.what,
                            depth(overlap)
                        ),
                    ));
                }
            }
        }
        // pairs that can overlap, from a tree of the axes (no all-pairs loop)
        for (i, j) in crate::neighbors::rod_pairs_within(&axes, 0.0) {
            if let Some(c) = rod_rod_contact(&axes[i], &axes[j], Junctions::Paper, 0.0) {
                if c.overlap > INITIAL_OVERLAP_TOLERANCE {
                    return Err(DemError::invalid(
                        format!("rods[{j}].position"),
                        fmt_vec(self.rods[j].position),
                        &format!(
                            "rods[{i}] and rods[{j}] interpenetrate by {} {tolerance}",
                            depth(c.overlap)
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

fn materials_list(m: &BTreeMap<String, MaterialSpec>) -> String {
    m.keys().map(String::as_str).collect::<Vec<_>>().join(", ")
}
