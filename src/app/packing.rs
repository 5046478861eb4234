//! Packings as CSV: rods read from and written to a table, so that one run's final state is
//! the next run's start.
//!
//! **Format.** A header, then one rod per line. Columns, by name in any order:
//! `x, y, z` (centre, m), `ax, ay, az` (axis), `radius`, `length` (m), `material` (a name of
//! the scene's materials); optional `vx, vy, vz` (m/s) and `wx, wy, wz` (rad/s), each group
//! all or none (absent: zero). An axis is normalised on read, except one already of unit
//! length to within 1e-12, which is kept as written so that a written state reads back bit
//! for bit; a zero axis is refused. Numbers are written as the shortest text that reads back
//! to the same `f64`, so write → read is exact, and read → write gives the same bytes for a
//! file this module wrote.

use crate::app::output::{fmt_num, write_atomic, OutputError};
use crate::error::DemError;
use crate::material::MaterialSet;
use crate::rod::RodBuilder;
use crate::world::RodWorld;
use rapier3d_f64::math::Vector;
use std::path::{Path, PathBuf};

/// [`fmt_num`], but a negative zero is written `-0`: a packing is the next run's state, read
/// back bit for bit.
fn exact_num(v: f64) -> String {
    if v == 0.0 && v.is_sign_negative() {
        "-0".to_string()
    } else {
        fmt_num(v)
    }
}

/// One rod of a packing.
#[derive(Clone, Debug, PartialEq)]
pub struct PackedRod {
    /// Centre (m).
    pub position: Vector,
    /// Unit axis.
    pub axis: Vector,
    /// Radius (m).
    pub radius: f64,
    /// Cylinder length (m).
    pub length: f64,
    /// Material name.
    pub material: String,
    /// Linear velocity (m/s).
    pub velocity: Vector,
    /// Angular velocity (rad/s).
    pub angular_velocity: Vector,
}

/// A packing file that cannot be read: the file, the line (1-based, the header is line 1),
/// the column and what is wrong.
#[derive(Debug)]
pub struct PackingError {
    /// The file.
    pub path: Option<PathBuf>,
    /// The line.
    pub line: Option<u64>,
    /// The column's name.
    pub column: Option<String>,
    /// What is wrong.
    pub message: String,
}

/// `file, line 3, column radius: message`, each part of the place only when known.
impl std::fmt::Display for PackingError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut place = Vec::new();
        if let Some(p) = &self.path {
            place.push(p.display().to_string());
        }
        if let Some(l) = self.line {
            place.push(format!("line {l}"));
        }
        if let Some(c) = &self.column {
            place.push(format!("column {c}"));
        }
        if !place.is_empty() {
            write!(f, "{}: ", place.join(", "))?;
        }
        f.write_str(&self.message)
    }
}

impl std::error::Error for PackingError {}

const REQUIRED: [&str; 9] = [
    "x", "y", "z", "ax", "ay", "az", "radius", "length", "material",
];
const VELOCITY: [&str; 3] = ["vx", "vy", "vz"];
const SPIN: [&str; 3] = ["wx", "wy", "wz"];

/// Reads a packing file.
pub fn read_packing(path: &Path) -> Result<Vec<PackedRod>, PackingError> {
    let text = std::fs::read_to_string(path).map_err(|e| PackingError {
        path: Some(path.to_path_buf()),
        line: None,
        column: None,
        message: format!("cannot read: {e}"),
    })?;
    parse_packing(&text).map_err(|mut e| {
        e.path = Some(path.to_path_buf());
        e
    })
}

/// Parses a packing from CSV text.
pub fn parse_packing(text: &str) -> Result<Vec<PackedRod>, PackingError> {
    let err = |line: Option<u64>, column: Option<&str>, message: String| PackingError {
        path: None,
        line,
        column: column.map(str::to_string),
        message,
    };
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header = reader
        .headers()
        .map_err(|e| err(Some(1), None, e.to_string()))?
        .clone();
    let find = |name: &str| header.iter().position(|h| h == name);
    for h in header.iter() {
        if !(REQUIRED.contains(&h) || VELOCITY.contains(&h) || SPIN.contains(&h)) {
            return Err(err(
                Some(1),
                Some(h),
                format!(
                    "unknown column (known: {}, {}, {})",
                    REQUIRED.join(", "),
                    VELOCITY.join(", "),
                    SPIN.join(", ")
                ),
            ));
        }
        if header.iter().filter(|g| *g == h).count() > 1 {
            return Err(err(Some(1), Some(h), "column given twice".into()));
        }
    }
    let mut required = [0usize; 9];
    for (slot, name) in required.iter_mut().zip(REQUIRED) {
        *slot = find(name).ok_or_else(|| err(Some(1), Some(name), "missing column".into()))?;
    }
    let group = |names: [&str; 3]| -> Result<Option<[usize; 3]>, PackingError> {
        let found = names.map(find);
        match found {
            [Some(a), Some(b), Some(c)] => Ok(Some([a, b, c])),
            [None, None, None] => Ok(None),
            _ => {
                let missing = names
                    .iter()
                    .zip(found)
                    .find(|(_, f)| f.is_none())
                    .map(|(n, _)| *n);
                Err(err(
                    Some(1),
                    missing,
                    format!("missing column: give all of {} or none", names.join(", ")),
                ))
            }
        }
    };
    let (velocity, spin) = (group(VELOCITY)?, group(SPIN)?);
    let mut rods = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map(|p| p.line());
            err(line, None, e.to_string())
        })?;
        let line = record.position().map(|p| p.line());
        let number = |k: usize| -> Result<f64, PackingError> {
            let name = header.get(k).unwrap_or("?");
            let field = record.get(k).unwrap_or("");
            match field.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(err(
                    line,
                    Some(name),
                    format!("\"{field}\" is not a finite number"),
                )),
            }
        };
        let vector = |k: [usize; 3]| -> Result<Vector, PackingError> {
            Ok(Vector::new(number(k[0])?, number(k[1])?, number(k[2])?))
        };
        let position = vector([required[0], required[1], required[2]])?;
        let raw = vector([required[3], required[4], required[5]])?;
        let n2 = raw.length_squared();
        if n2 == 0.0 || !n2.is_finite() {
            return Err(err(
                line,
                Some("ax"),
                format!("axis {:?} is zero or too long", raw.to_array()),
            ));
        }
        let axis = if (n2 - 1.0).abs() <= 1e-12 {
            raw
        } else {
            raw / n2.sqrt()
        };
        let radius = number(required[6])?;
        if radius <= 0.0 {
            return Err(err(
                line,
                Some("radius"),
                format!("{radius} must be a positive length in metres"),
            ));
        }
        let length = number(required[7])?;
        if length < 0.0 {
            return Err(err(
                line,
                Some("length"),
                format!("{length} must be a length >= 0 in metres"),
            ));
        }
        let material = record.get(required[8]).unwrap_or("").to_string();
        if material.is_empty() {
            return Err(err(line, Some("material"), "empty material name".into()));
        }
        rods.push(PackedRod {
            position,
            axis,
            radius,
            length,
            material,
            velocity: velocity.map(vector).transpose()?.unwrap_or(Vector::ZERO),
            angular_velocity: spin.map(vector).transpose()?.unwrap_or(Vector::ZERO),
        });
    }
    Ok(rods)
}

/// Writes a packing whole (a temporary file renamed over `path`); with `velocities`, the
/// six velocity columns too.
pub fn write_packing(path: &Path, rods: &[PackedRod], velocities: bool) -> Result<(), OutputError> {
    write_atomic(path, |out| {
        let mut w = csv::Writer::from_writer(out);
        let mut header: Vec<&str> = REQUIRED.to_vec();
        if velocities {
            header.extend(VELOCITY);
            header.extend(SPIN);
        }
        w.write_record(&header)?;
        let mut fields: Vec<String> = Vec::with_capacity(15);
        for r in rods {
            fields.clear();
            for v in [r.position, r.axis] {
                fields.extend(v.to_array().map(exact_num));
            }
            fields.push(exact_num(r.radius));
            fields.push(exact_num(r.length));
            fields.push(r.material.clone());
            if velocities {
                for v in [r.velocity, r.angular_velocity] {
                    fields.extend(v.to_array().map(exact_num));
                }
            }
            w.write_record(&fields)?;
        }
        w.flush()?;
        Ok(())
    })
}

/// The world's rods still present, as a packing.
pub fn packing_from_world(world: &RodWorld) -> Vec<PackedRod> {
    let mut out = Vec::with_capacity(world.dem.rod_count());
    for (h, shape, mat) in world.dem.present_rods() {
        let Some(rb) = world.physics.bodies.get(h.body) else {
            continue;
        };
        let pose = rb.position();
        out.push(PackedRod {
            position: pose.translation,
            axis: pose.rotation * Vector::Z,
            radius: shape.radius,
            length: shape.length,
            material: world.dem.materials().name_of(mat).to_string(),
            velocity: rb.linvel(),
            angular_velocity: rb.angvel(),
        });
    }
    out
}

impl PackedRod {
    /// The rod's builder, its material looked up in `materials`; `what` names the rod.
    pub fn builder(&self, materials: &MaterialSet, what: &str) -> Result<RodBuilder, DemError> {
        let id = materials.id(&self.material).ok_or_else(|| {
            DemError::unknown(
                format!("{what}.material"),
                &self.material,
                "unknown material",
            )
        })?;
        let b = RodBuilder::new(self.radius, self.length, id)
            .translation(self.position)
            .axis(self.axis)
            .linvel(self.velocity)
            .angvel(self.angular_velocity);
        b.validate(what)?;
        Ok(b)
    }
}

/// Builders for every rod of a packing read from a file; a rod is named by its line
/// (`packing line 7`, the header being line 1).
pub fn packing_builders(
    rods: &[PackedRod],
    materials: &MaterialSet,
) -> Result<Vec<RodBuilder>, DemError> {
    rods.iter()
        .enumerate()
        .map(|(i, r)| r.builder(materials, &format!("packing line {}", i + 2)))
        .collect()
}
