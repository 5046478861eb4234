//! A time series of the bulk measurements over a region, sampled at an interval and written
//! whole to a CSV file.

use super::{
    coordination, in_azimuthal_frame, kinetic_energy, mean_angle_deg, nematic_order, rod_states,
    volume_fraction, RodState,
};
use crate::app::output::{fmt_num, write_atomic, OutputError};
use crate::app::region::Region;
use crate::error::DemError;
use crate::world::RodWorld;
use rapier3d_f64::math::Vector;
use std::path::Path;

/// What to measure, as written in scene files. Defaults: `flow_direction` none (no angle
/// column values), `min_normal_force` 0 N, `start` 0 s.
///
/// ```json
/// { "region": { "box": { "min": [0, -0.05, 0], "max": [0.3, 0.05, 0.03] } },
///   "interval": 0.01, "flow_direction": [1, 0, 0] }
/// ```
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasureSpec {
    /// A name for the output files (`measure_<name>.csv`); absent: `measure<index>`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The region measured.
    pub region: Region,
    /// Sampling interval (s), > 0.
    pub interval: f64,
    /// First sample time (s).
    #[serde(default)]
    pub start: f64,
    /// The flow direction for the mean angle of the axes: a direction `[x, y, z]` (any
    /// length), or `{"azimuthal": {"point": [..], "axis": [..]}}` for a flow turning about a
    /// line (a drum, an annular shear cell), the direction then being each rod's own e_φ
    /// and S2 and the director computed in the local (radial, azimuthal, axial) frame (see
    /// [`FlowDirection`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flow_direction: Option<FlowDirection>,
    /// Contacts at or below this normal force (N) are not counted in the coordination.
    #[serde(default)]
    pub min_normal_force: f64,
}

/// The flow direction of a measurement, as written in scene files: `[x, y, z]` or
/// `{"azimuthal": {"point": [x, y, z], "axis": [x, y, z]}}`.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(untagged)]
pub enum FlowDirection {
    /// One direction everywhere (any length).
    Fixed([f64; 3]),
    /// Turning about a line.
    Azimuthal {
        /// The line.
        azimuthal: AzimuthalSpec,
    },
}

/// The line a flow turns about (right-handed about `axis`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AzimuthalSpec {
    /// A point of the line (m).
    pub point: [f64; 3],
    /// Its direction (any length).
    pub axis: [f64; 3],
}

impl<'de> serde::Deserialize<'de> for FlowDirection {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::{self, MapAccess, SeqAccess, Visitor};
        use serde::Deserialize;
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = FlowDirection;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(
                    "a direction [x, y, z] or {\"azimuthal\": {\"point\": [..], \"axis\": [..]}}",
                )
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<FlowDirection, A::Error> {
                <[f64; 3]>::deserialize(de::value::SeqAccessDeserializer::new(seq))
                    .map(FlowDirection::Fixed)
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<FlowDirection, A::Error> {
                #[derive(serde::Deserialize)]
                #[serde(deny_unknown_fields)]
                struct Tagged {
                    azimuthal: AzimuthalSpec,
                }
                Tagged::deserialize(de::value::MapAccessDeserializer::new(map)).map(|t| {
                    FlowDirection::Azimuthal {
                        azimuthal: t.azimuthal,
                    }
                })
            }
        }
        d.deserialize_any(V)
    }
}

/// A checked flow direction.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Flow {
    Fixed(Vector),
    Azimuthal { point: Vector, axis: Vector },
}

/// One sample. With an azimuthal flow direction the director's components are (radial,
/// azimuthal, axial).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasureRow {
    /// Time (s).
    pub time: f64,
    /// Rods whose centre is inside.
    pub rods: usize,
    /// Volume fraction (exact volume inside).
    pub volume_fraction: f64,
    /// Rod-rod contacts per rod.
    pub coordination: f64,
    /// Rod-wall contacts per rod.
    pub wall_coordination: f64,
    /// Nematic S2 (`None`: no rod inside).
    pub s2: Option<f64>,
    /// Director.
    pub director: Option<Vector>,
    /// Mean angle to the flow direction (degrees).
    pub mean_angle_deg: Option<f64>,
    /// Translational kinetic energy (J).
    pub kinetic_translational: f64,
    /// Rotational kinetic energy (J).
    pub kinetic_rotational: f64,
}

/// The column names of [`Recorder::write_csv`].
pub const COLUMNS: [&str; 13] = [
    "time_s",
    "rods",
    "volume_fraction",
    "coordination",
    "wall_coordination",
    "s2",
    "director_x",
    "director_y",
    "director_z",
    "mean_angle_deg",
    "kinetic_translational_J",
    "kinetic_rotational_J",
    "kinetic_total_J",
];

/// A measurement's state in a checkpoint ([`Recorder::state`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasureState {
    /// Samples due so far.
    pub samples_taken: u64,
    /// The rows.
    pub rows: Vec<[Option<f64>; 12]>,
}

/// Samples the measurements at an interval (see [`MeasureSpec`]).
#[derive(Clone, Debug)]
pub struct Recorder {
    region: Region,
    interval: f64,
    start: f64,
    direction: Option<Flow>,
    min_normal_force: f64,
    samples_taken: u64,
    rows: Vec<MeasureRow>,
    states: Vec<RodState>,
    local: Vec<RodState>,
    flags: Vec<bool>,
}

impl MeasureSpec {
    /// The recorder; field names start with `what`.
    pub fn recorder(&self, what: &str) -> Result<Recorder, DemError> {
        let region = self.region.checked(&format!("{what}.region"))?;
        if !(self.interval > 0.0 && self.interval.is_finite()) {
            return Err(DemError::invalid(
                format!("{what}.interval"),
                self.interval,
                "must be a positive time in seconds",
            ));
        }
        if !self.start.is_finite() {
            return Err(DemError::invalid(
                format!("{what}.start"),
                self.start,
                "must be a finite time in seconds",
            ));
        }
        let unit = |d: [f64; 3], field: String| {
            let v = Vector::from_array(d);
            if v.length() > 0.0 && v.is_finite() {
                Ok(v.normalize())
            } else {
                Err(DemError::invalid(
                    field,
                    format!("{d:?}"),
                    "must be a finite non-zero direction",
                ))
            }
        };
        let field = format!("{what}.flow_direction");
        let direction = match &self.flow_direction {
            None => None,
            Some(FlowDirection::Fixed(d)) => Some(Flow::Fixed(unit(*d, field)?)),
            Some(FlowDirection::Azimuthal { azimuthal: a }) => {
                let point = Vector::from_array(a.point);
                if !point.is_finite() {
                    return Err(DemError::invalid(
                        format!("{field}.azimuthal.point"),
                        format!("{:?}", a.point),
                        "must be finite (m)",
                    ));
                }
                let axis = unit(a.axis, format!("{field}.azimuthal.axis"))?;
                Some(Flow::Azimuthal { point, axis })
            }
        };
        if !(self.min_normal_force >= 0.0 && self.min_normal_force.is_finite()) {
            return Err(DemError::invalid(
                format!("{what}.min_normal_force"),
                self.min_normal_force,
                "must be a force >= 0 in newtons",
            ));
        }
        Ok(Recorder {
            region,
            interval: self.interval,
            start: self.start,
            direction,
            min_normal_force: self.min_normal_force,
            samples_taken: 0,
            rows: Vec::new(),
            states: Vec::new(),
            local: Vec::new(),
            flags: Vec::new(),
        })
    }
}

impl Recorder {
    /// The time of the next sample (s).
    pub fn next_time(&self) -> f64 {
        self.start + self.samples_taken as f64 * self.interval
    }

    /// Takes a sample if one is due at the world's time; whether it did. Sample k is due at
    /// `start + k interval` (no drift); a late call takes one sample and skips to the next
    /// due time after the world's.
    pub fn sample(&mut self, world: &RodWorld) -> bool {
        let t = world.time();
        // A step's end rounds to a hair before the due time: accept 1e-9 of a step early.
        if t < self.next_time() - 1e-9 * world.time_step().max(0.0) {
            return false;
        }
        let row = self.measure(world);
        self.rows.push(row);
        while self.next_time() <= t + 1e-9 * world.time_step().max(0.0) {
            self.samples_taken += 1;
        }
        true
    }

    /// Measures now, without recording.
    pub fn measure(&mut self, world: &RodWorld) -> MeasureRow {
        self.states.clear();
        self.states.extend(rod_states(world));
        let rods = &self.states;
        let (phi, _) = volume_fraction(rods, &self.region);
        let z = coordination(
            rods,
            world.contacts(),
            &self.region,
            self.min_normal_force,
            &mut self.flags,
        );
        // the axes for order and angle: world components, or the local cylindrical frame's
        let (axes, direction) = match self.direction {
            None => (rods, None),
            Some(Flow::Fixed(d)) => (rods, Some(d)),
            Some(Flow::Azimuthal { point, axis }) => {
                in_azimuthal_frame(rods, point, axis, &mut self.local);
                (&self.local, Some(Vector::Y))
            }
        };
        let order = nematic_order(axes, &self.region);
        let mean_angle = direction.and_then(|d| mean_angle_deg(axes, &self.region, d));
        let ke = kinetic_energy(rods, &self.region);
        MeasureRow {
            time: world.time(),
            rods: ke.rods,
            volume_fraction: phi,
            coordination: z.rod_contacts,
            wall_coordination: z.wall_contacts,
            s2: order.map(|o| o.s2),
            director: order.map(|o| o.director),
            mean_angle_deg: mean_angle,
            kinetic_translational: ke.translational,
            kinetic_rotational: ke.rotational,
        }
    }

    /// What a resumed run needs: the samples so far (each as its [`COLUMNS`] but the last,
    /// an undefined value as `None`) and how many were due.
    pub fn state(&self) -> MeasureState {
        MeasureState {
            samples_taken: self.samples_taken,
            rows: self
                .rows
                .iter()
                .map(|r| {
                    let d = r.director;
                    [
                        Some(r.time),
                        Some(r.rods as f64),
                        Some(r.volume_fraction),
                        Some(r.coordination),
                        Some(r.wall_coordination),
                        r.s2,
                        d.map(|d| d.x),
                        d.map(|d| d.y),
                        d.map(|d| d.z),
                        r.mean_angle_deg,
                        Some(r.kinetic_translational),
                        Some(r.kinetic_rotational),
                    ]
                })
                .collect(),
        }
    }

    /// Continues from a [`Recorder::state`].
    pub fn set_state(&mut self, state: &MeasureState) {
        self.samples_taken = state.samples_taken;
        self.rows = state
            .rows
            .iter()
            .map(|v| {
                let f = |k: usize| v[k].unwrap_or(f64::NAN);
                MeasureRow {
                    time: f(0),
                    rods: f(1) as usize,
                    volume_fraction: f(2),
                    coordination: f(3),
                    wall_coordination: f(4),
                    s2: v[5],
                    director: match (v[6], v[7], v[8]) {
                        (Some(x), Some(y), Some(z)) => Some(Vector::new(x, y, z)),
                        _ => None,
                    },
                    mean_angle_deg: v[9],
                    kinetic_translational: f(10),
                    kinetic_rotational: f(11),
                }
            })
            .collect();
    }

    /// The samples so far.
    pub fn rows(&self) -> &[MeasureRow] {
        &self.rows
    }

    /// Writes the samples as CSV (columns [`COLUMNS`]; an empty field where a value is
    /// undefined), whole: a temporary file renamed over `path`.
    pub fn write_csv(&self, path: &Path) -> Result<(), OutputError> {
        write_atomic(path, |out| {
            writeln!(out, "{}", COLUMNS.join(","))?;
            let opt = |v: Option<f64>| v.map(fmt_num).unwrap_or_default();
            for r in &self.rows {
                writeln!(
                    out,
                    "{},{},{},{},{},{},{},{},{},{},{},{},{}",
                    fmt_num(r.time),
                    r.rods,
                    fmt_num(r.volume_fraction),
                    fmt_num(r.coordination),
                    fmt_num(r.wall_coordination),
                    opt(r.s2),
                    opt(r.director.map(|d| d.x)),
                    opt(r.director.map(|d| d.y)),
                    opt(r.director.map(|d| d.z)),
                    opt(r.mean_angle_deg),
                    fmt_num(r.kinetic_translational),
                    fmt_num(r.kinetic_rotational),
                    fmt_num(r.kinetic_translational + r.kinetic_rotational),
                )?;
            }
            Ok(())
        })
    }
}
