//! The measured time histories: a CSV with the columns `time` (s), `rod` (index in the
//! scene's `rods`), `x` (m) and optionally `y`, `z` (m); `time_s`, `x_m`, `y_m`, `z_m` are
//! accepted for the same columns, so a `trajectory.csv` can serve as a measurement. Other
//! columns are ignored. Every given coordinate of every row is one observation.

use crate::app::sweep::SweepError;
use std::path::Path;

/// The coordinates a measurement may give.
pub const AXES: [&str; 3] = ["x", "y", "z"];

/// One measured value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observation {
    /// Time (s).
    pub time: f64,
    /// Rod index.
    pub rod: usize,
    /// 0, 1, 2 for x, y, z.
    pub axis: usize,
    /// The value (m).
    pub value: f64,
}

fn bad(path: &Path, message: String) -> SweepError {
    SweepError::File {
        path: path.to_path_buf(),
        message,
    }
}

/// Reads a measurement file.
pub fn read(path: &Path) -> Result<Vec<Observation>, SweepError> {
    let mut reader = csv::Reader::from_path(path).map_err(|e| bad(path, e.to_string()))?;
    let header = reader
        .headers()
        .map_err(|e| bad(path, e.to_string()))?
        .clone();
    let find = |names: [&str; 2]| header.iter().position(|h| names.contains(&h.trim()));
    let columns = || header.iter().collect::<Vec<_>>().join(", ");
    let time = find(["time", "time_s"])
        .ok_or_else(|| bad(path, format!("no column \"time\" (columns: {})", columns())))?;
    let rod = find(["rod", "rod"])
        .ok_or_else(|| bad(path, format!("no column \"rod\" (columns: {})", columns())))?;
    let axes: Vec<Option<usize>> = [["x", "x_m"], ["y", "y_m"], ["z", "z_m"]]
        .into_iter()
        .map(find)
        .collect();
    if axes[0].is_none() {
        return Err(bad(
            path,
            format!("no column \"x\" (columns: {})", columns()),
        ));
    }
    let mut out = Vec::new();
    for (line, record) in reader.records().enumerate() {
        let record = record.map_err(|e| bad(path, e.to_string()))?;
        let row = line + 2; // 1-based, after the header
        let cell = |i: usize| -> Result<f64, SweepError> {
            let text = record.get(i).unwrap_or("").trim();
            match text.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(bad(
                    path,
                    format!(
                        "line {row}: {} = \"{text}\" is not a finite number",
                        &header[i]
                    ),
                )),
            }
        };
        let t = cell(time)?;
        let r = cell(rod)?;
        if t < 0.0 {
            return Err(bad(path, format!("line {row}: time = {t}: must be >= 0")));
        }
        if !(r >= 0.0 && r.fract() == 0.0) {
            return Err(bad(path, format!("line {row}: rod = {r}: not a rod index")));
        }
        for (axis, column) in axes.iter().enumerate() {
            if let Some(i) = column {
                out.push(Observation {
                    time: t,
                    rod: r as usize,
                    axis,
                    value: cell(*i)?,
                });
            }
        }
    }
    if out.is_empty() {
        return Err(bad(path, "no measured rows".to_string()));
    }
    Ok(out)
}
