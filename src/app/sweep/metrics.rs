//! What the manifest reports of each run: values of `summary.json` by JSON pointer, and
//! measures of `trajectory.csv` by column name (a column at a time, linearly interpolated
//! between samples; the first time a column passes a value). Columns are found by their
//! header names, never by position, so that added or renamed columns elsewhere do not shift
//! what a sweep reads.

use super::pointer::Pointer;
use crate::app::scene::Scene;
use serde::Deserialize;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;

/// The trajectory's time and rod columns (`"trajectory": {"time": ..., "rod": ...}`).
#[derive(Deserialize, Debug, Clone, PartialEq, Eq)]
#[serde(deny_unknown_fields)]
pub struct TrajectoryColumns {
    /// Time column; default `time_s`.
    #[serde(default = "default_time")]
    pub time: String,
    /// Rod index column; default `rod`.
    #[serde(default = "default_rod")]
    pub rod: String,
}

fn default_time() -> String {
    "time_s".to_string()
}
fn default_rod() -> String {
    "rod".to_string()
}

impl Default for TrajectoryColumns {
    fn default() -> Self {
        TrajectoryColumns {
            time: default_time(),
            rod: default_rod(),
        }
    }
}

/// A metric: one manifest column.
#[derive(Clone, Debug)]
pub struct Metric {
    /// Where it came from (`metrics[2]`).
    pub field: String,
    /// The manifest column.
    pub name: String,
    /// What it measures.
    pub kind: MetricKind,
}

/// What a metric measures.
#[derive(Clone, Debug)]
pub enum MetricKind {
    /// A number in summary.json (null: empty cell).
    Summary(Pointer),
    /// A trajectory column of a rod at a time (s), linearly interpolated.
    At {
        /// Rod index.
        rod: usize,
        /// Column name.
        column: String,
        /// Time (s).
        time: f64,
    },
    /// The first time (s) a rod's column reaches a value from the side it starts on, linearly
    /// interpolated between the samples around the crossing (empty cell: never).
    FirstPasses {
        /// Rod index.
        rod: usize,
        /// Column name.
        column: String,
        /// The value.
        value: f64,
    },
}

impl Metric {
    /// Checks the metric against a variant's scene: the column is one the run's
    /// `trajectory.csv` has, the rod exists, the time is within the run.
    pub fn check(&self, scene: &Scene) -> Result<(), String> {
        if let Some(column) = self.column() {
            let header = crate::app::output::TRAJECTORY_HEADER;
            if !header.contains(&column) {
                return Err(format!(
                    "{}.column = \"{column}\": not a column of a run's trajectory.csv ({})",
                    self.field,
                    header.join(", ")
                ));
            }
        }
        let rod = match &self.kind {
            MetricKind::Summary(_) => return Ok(()),
            MetricKind::At { rod, time, .. } => {
                if *time > scene.duration {
                    return Err(format!(
                        "{}.at = {time}: after the end of the run ({} s)",
                        self.field, scene.duration
                    ));
                }
                *rod
            }
            MetricKind::FirstPasses { rod, .. } => *rod,
        };
        if rod >= scene.rods.len() {
            return Err(format!(
                "{}.rod = {rod}: the scene has {} rods (0 to {})",
                self.field,
                scene.rods.len(),
                scene.rods.len() - 1
            ));
        }
        Ok(())
    }

    /// The trajectory column this metric reads, if any.
    pub fn column(&self) -> Option<&str> {
        match &self.kind {
            MetricKind::Summary(_) => None,
            MetricKind::At { column, .. } | MetricKind::FirstPasses { column, .. } => Some(column),
        }
    }

    /// Evaluates the metric on a run's summary and trajectory: a number, `None` for an empty
    /// cell (a null in the summary, a value never passed), or an error naming the metric.
    pub fn evaluate(
        &self,
        summary: &Value,
        trajectory: &Trajectory,
    ) -> Result<Option<f64>, String> {
        let named = |m: String| format!("metric \"{}\" ({}): {m}", self.name, self.field);
        match &self.kind {
            MetricKind::Summary(p) => match p.get(summary) {
                None => Err(named(format!("summary.json has no {p}"))),
                Some(Value::Null) => Ok(None),
                Some(v) => v
                    .as_f64()
                    .map(Some)
                    .ok_or_else(|| named(format!("{p} in summary.json is {v}, not a number"))),
            },
            MetricKind::At { rod, column, time } => {
                let (t, x) = trajectory.series(*rod, column).map_err(named)?;
                interpolate(t, x, *time).map(Some).map_err(named)
            }
            MetricKind::FirstPasses { rod, column, value } => {
                let (t, x) = trajectory.series(*rod, column).map_err(named)?;
                Ok(first_passage(t, x, *value))
            }
        }
    }
}

/// Some columns of a trajectory table, per rod, in time order.
#[derive(Clone, Debug, Default)]
pub struct Trajectory {
    columns: Vec<String>,
    /// Per rod: times, then one vector per column.
    rods: BTreeMap<usize, (Vec<f64>, Vec<Vec<f64>>)>,
}

impl Trajectory {
    /// Reads `columns` of a trajectory CSV, by header name. Errors name the file and the
    /// missing column or bad cell.
    pub fn read(
        path: &Path,
        names: &TrajectoryColumns,
        columns: &[String],
    ) -> Result<Self, String> {
        let mut reader = csv::Reader::from_path(path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let header = reader
            .headers()
            .map_err(|e| format!("{}: {e}", path.display()))?
            .clone();
        let find = |name: &str| {
            header.iter().position(|h| h == name).ok_or_else(|| {
                format!(
                    "{} has no column \"{name}\" (columns: {})",
                    path.display(),
                    header.iter().collect::<Vec<_>>().join(", ")
                )
            })
        };
        let time_at = find(&names.time)?;
        let rod_at = find(&names.rod)?;
        let at: Vec<usize> = columns.iter().map(|c| find(c)).collect::<Result<_, _>>()?;
        let mut out = Trajectory {
            columns: columns.to_vec(),
            rods: BTreeMap::new(),
        };
        for (line, record) in reader.records().enumerate() {
            let record = record.map_err(|e| format!("{}: {e}", path.display()))?;
            let cell = |i: usize| -> Result<f64, String> {
                let text = record.get(i).unwrap_or("");
                text.parse().map_err(|_| {
                    format!(
                        "{} row {}: {} = \"{text}\" is not a number",
                        path.display(),
                        line + 1,
                        header.get(i).unwrap_or("?")
                    )
                })
            };
            let rod = cell(rod_at)?;
            if !(rod >= 0.0 && rod.fract() == 0.0) {
                return Err(format!(
                    "{} row {}: {} = {rod} is not a rod index",
                    path.display(),
                    line + 1,
                    names.rod
                ));
            }
            let entry = out
                .rods
                .entry(rod as usize)
                .or_insert_with(|| (Vec::new(), vec![Vec::new(); at.len()]));
            let t = cell(time_at)?;
            if entry.0.last().is_some_and(|last| t <= *last) {
                return Err(format!(
                    "{} row {}: times of rod {} do not increase ({t} s)",
                    path.display(),
                    line + 1,
                    rod
                ));
            }
            entry.0.push(t);
            for (k, &i) in at.iter().enumerate() {
                entry.1[k].push(cell(i)?);
            }
        }
        Ok(out)
    }

    /// Times and values of one column of one rod.
    pub fn series(&self, rod: usize, column: &str) -> Result<(&[f64], &[f64]), String> {
        let (times, values) = self
            .rods
            .get(&rod)
            .ok_or_else(|| format!("the trajectory has no rows for rod {rod}"))?;
        let k = (self.columns.iter().position(|c| c == column))
            .ok_or_else(|| format!("column \"{column}\" was not read"))?;
        Ok((times, &values[k]))
    }
}

/// How far past the last sample (s) a time is still taken as the last sample: the run's last
/// sample is at its last step, whose time carries the rounding of the sum of steps.
const END_SLACK: f64 = 1e-9;

/// The value at time `t` by linear interpolation between the samples around it; an error
/// outside the samples.
pub fn interpolate(times: &[f64], values: &[f64], t: f64) -> Result<f64, String> {
    let (Some(&first), Some(&last)) = (times.first(), times.last()) else {
        return Err("no samples".to_string());
    };
    if t < first || t > last + END_SLACK {
        return Err(format!(
            "t = {t} s is outside the samples ({first} to {last} s)"
        ));
    }
    if t >= last {
        return Ok(values[values.len() - 1]);
    }
    // First sample at or after t; t < last, so it exists.
    let j = times.partition_point(|&s| s < t);
    if times[j] == t {
        return Ok(values[j]);
    }
    let (t0, t1, x0, x1) = (times[j - 1], times[j], values[j - 1], values[j]);
    Ok(x0 + (x1 - x0) * (t - t0) / (t1 - t0))
}

/// The first time the values reach `v`, coming from the side of the first sample; linear
/// interpolation between the two samples around the crossing. `None` if they never do.
pub fn first_passage(times: &[f64], values: &[f64], v: f64) -> Option<f64> {
    let (&x0, &t0) = (values.first()?, times.first()?);
    if x0 == v {
        return Some(t0);
    }
    let rising = v > x0;
    let reached = |x: f64| if rising { x >= v } else { x <= v };
    let j = values.iter().position(|&x| reached(x))?;
    let (ta, tb, xa, xb) = (times[j - 1], times[j], values[j - 1], values[j]);
    Some(ta + (tb - ta) * (v - xa) / (xb - xa))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_is_linear_and_bounded() {
        let t = [0.0, 0.1, 0.2];
        let x = [0.0, 1.0, 3.0];
        assert_eq!(interpolate(&t, &x, 0.05).unwrap(), 0.5);
        assert_eq!(interpolate(&t, &x, 0.1).unwrap(), 1.0);
        assert!((interpolate(&t, &x, 0.15).unwrap() - 2.0).abs() < 1e-12);
        assert_eq!(interpolate(&t, &x, 0.2).unwrap(), 3.0);
        assert!(interpolate(&t, &x, 0.3).unwrap_err().contains("outside"));
        assert!(interpolate(&t, &x, -0.1).is_err());
    }

    #[test]
    fn first_passage_either_way() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let x = [0.0, 2.0, 4.0, 1.0];
        assert_eq!(first_passage(&t, &x, 1.0), Some(0.5));
        assert_eq!(first_passage(&t, &x, 4.0), Some(2.0));
        assert_eq!(first_passage(&t, &x, 5.0), None);
        let down = [5.0, 3.0, 1.0];
        assert_eq!(first_passage(&t[..3], &down, 2.0), Some(1.5));
        assert_eq!(first_passage(&t, &x, 0.0), Some(0.0));
    }
}
