//! The files of a bulk run and its summary.

use super::BulkRun;
use crate::app::measure::{flow_rate, FlowSample, MeasureRow};
use crate::app::output::{palette, plot_panels_own_y, write_atomic, OutputError, Series};
use crate::app::packing::{packing_from_world, write_packing};
use crate::app::sink::mass_rates;
use crate::world::RodWorld;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// What a pour did.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct PourSummary {
    /// The pour (`pour[0]`).
    pub name: String,
    /// Rods inserted.
    pub poured: u64,
    /// Rods the pour was to insert in all.
    pub total: u64,
}

/// What a sink removed.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct SinkSummary {
    /// The sink's name.
    pub name: String,
    /// Rods removed.
    pub removed: u64,
    /// Their mass (kg).
    pub mass: f64,
    /// Mean mass flow rate over the second half of the sampled series (kg/s), if it has two
    /// samples there.
    pub mass_rate: Option<f64>,
    /// Its Poisson uncertainty (kg/s).
    pub mass_rate_uncertainty: Option<f64>,
    /// The window of that rate (s).
    pub window: Option<(f64, f64)>,
}

/// Means of a measurement's samples.
#[derive(Clone, Debug, Serialize, PartialEq, Default)]
pub struct MeasureMeans {
    /// Volume fraction.
    pub volume_fraction: f64,
    /// Rod-rod contacts per rod.
    pub coordination: f64,
    /// Rod-wall contacts per rod.
    pub wall_coordination: f64,
    /// S2 (over the samples that have one).
    pub s2: Option<f64>,
    /// Mean angle to the flow direction (degrees; over the samples that have one).
    pub mean_angle_deg: Option<f64>,
    /// Kinetic energy, translational plus rotational (J).
    pub kinetic_energy: f64,
    /// Rods inside.
    pub rods: f64,
}

/// A measurement's summary.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct MeasureSummary {
    /// The measurement's name.
    pub name: String,
    /// Samples taken.
    pub samples: usize,
    /// The last sample.
    pub last: Option<MeasureMeans>,
    /// The means over the second half of the samples (in time).
    pub second_half: Option<MeasureMeans>,
}

/// `bulk_summary.json`.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct BulkSummary {
    /// The pours.
    pub pours: Vec<PourSummary>,
    /// The sinks.
    pub sinks: Vec<SinkSummary>,
    /// The measurements.
    pub measurements: Vec<MeasureSummary>,
}

fn means(rows: &[MeasureRow]) -> Option<MeasureMeans> {
    if rows.is_empty() {
        return None;
    }
    let n = rows.len() as f64;
    let mean = |f: &dyn Fn(&MeasureRow) -> f64| rows.iter().map(f).sum::<f64>() / n;
    let mean_opt = |f: &dyn Fn(&MeasureRow) -> Option<f64>| {
        let v: Vec<f64> = rows.iter().filter_map(f).collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    };
    Some(MeasureMeans {
        volume_fraction: mean(&|r| r.volume_fraction),
        coordination: mean(&|r| r.coordination),
        wall_coordination: mean(&|r| r.wall_coordination),
        s2: mean_opt(&|r| r.s2),
        mean_angle_deg: mean_opt(&|r| r.mean_angle_deg),
        kinetic_energy: mean(&|r| r.kinetic_translational + r.kinetic_rotational),
        rods: mean(&|r| r.rods as f64),
    })
}

/// The second half (in time) of a series of samples.
fn second_half<T>(rows: &[T], time: impl Fn(&T) -> f64) -> &[T] {
    let (Some(first), Some(last)) = (rows.first(), rows.last()) else {
        return rows;
    };
    let middle = 0.5 * (time(first) + time(last));
    let k = rows.partition_point(|r| time(r) < middle);
    &rows[k..]
}

pub(super) fn summary(run: &BulkRun) -> BulkSummary {
    BulkSummary {
        pours: run
            .pours
            .iter()
            .map(|(name, p)| PourSummary {
                name: name.clone(),
                poured: p.poured(),
                total: p.total(),
            })
            .collect(),
        sinks: run
            .sinks
            .iter()
            .map(|(name, s)| {
                let half = second_half(s.series(), |f| f.time);
                let rate = match (half.first(), half.last()) {
                    (Some(a), Some(b)) => flow_rate(half, a.time, b.time),
                    _ => None,
                };
                SinkSummary {
                    name: name.clone(),
                    removed: s.count,
                    mass: s.mass,
                    mass_rate: rate.map(|r| r.mass_rate),
                    mass_rate_uncertainty: rate.and_then(|r| r.mass_uncertainty),
                    window: rate.map(|r| r.window),
                }
            })
            .collect(),
        measurements: run
            .recorders
            .iter()
            .map(|(name, r)| MeasureSummary {
                name: name.clone(),
                samples: r.rows().len(),
                last: means(&r.rows()[r.rows().len().saturating_sub(1)..]),
                second_half: means(second_half(r.rows(), |row| row.time)),
            })
            .collect(),
    }
}

pub(super) fn write_all(
    run: &BulkRun,
    dir: &Path,
    world: &RodWorld,
) -> Result<Vec<PathBuf>, OutputError> {
    let mut written = Vec::new();
    for (name, recorder) in &run.recorders {
        let csv = dir.join(format!("measure_{name}.csv"));
        recorder.write_csv(&csv)?;
        written.push(csv);
        if recorder.rows().len() >= 2 {
            let png = dir.join(format!("measure_{name}.png"));
            plot_measure(&png, name, recorder.rows())?;
            written.push(png);
        }
    }
    for (name, sink) in &run.sinks {
        let csv = dir.join(format!("sink_{name}.csv"));
        sink.write_csv(&csv)?;
        written.push(csv);
        if sink.series().len() >= 2 {
            let png = dir.join(format!("sink_{name}.png"));
            plot_sink(&png, name, sink.series())?;
            written.push(png);
        }
    }
    let json = serde_json::to_string_pretty(&summary(run)).expect("summary serialises");
    let path = dir.join("bulk_summary.json");
    write_atomic(&path, |w| w.write_all(json.as_bytes()))?;
    written.push(path);
    if run.write_packing {
        let path = dir.join("packing.csv");
        write_packing(&path, &packing_from_world(world), true)?;
        written.push(path);
    }
    Ok(written)
}

fn line(label: &str, points: Vec<(f64, f64)>, k: usize) -> Series {
    Series {
        label: label.to_string(),
        points,
        color: palette(k),
        dashed: false,
    }
}

fn plot_sink(path: &Path, name: &str, series: &[FlowSample]) -> Result<(), OutputError> {
    let mass = series.iter().map(|s| (s.time, s.mass * 1e3)).collect();
    let rate = mass_rates(series)
        .filter_map(|(t, r)| r.map(|r| (t, r * 1e3)))
        .collect::<Vec<_>>();
    let mut panels = vec![(
        "removed mass".to_string(),
        "mass (g)".to_string(),
        vec![line("", mass, 0)],
    )];
    if !rate.is_empty() {
        panels.push((
            "mass flow rate".to_string(),
            "rate (g/s)".to_string(),
            vec![line("", rate, 1)],
        ));
    }
    plot_panels_own_y(path, &format!("sink '{name}'"), "time t (s)", &panels)
}

fn plot_measure(path: &Path, name: &str, rows: &[MeasureRow]) -> Result<(), OutputError> {
    let pick = |f: &dyn Fn(&MeasureRow) -> Option<f64>| -> Vec<(f64, f64)> {
        rows.iter()
            .filter_map(|r| f(r).filter(|v| v.is_finite()).map(|v| (r.time, v)))
            .collect()
    };
    let mut panels = vec![
        (
            "volume fraction".to_string(),
            "φ".to_string(),
            vec![line("", pick(&|r| Some(r.volume_fraction)), 0)],
        ),
        (
            "contacts per rod".to_string(),
            "contacts".to_string(),
            vec![
                line("rods", pick(&|r| Some(r.coordination)), 1),
                line("walls", pick(&|r| Some(r.wall_coordination)), 2),
            ],
        ),
    ];
    let s2 = pick(&|r| r.s2);
    if !s2.is_empty() {
        panels.push((
            "nematic order".to_string(),
            "S2".to_string(),
            vec![line("", s2, 3)],
        ));
    }
    let angle = pick(&|r| r.mean_angle_deg);
    if !angle.is_empty() {
        panels.push((
            "mean angle to the flow".to_string(),
            "angle (°)".to_string(),
            vec![line("", angle, 4)],
        ));
    }
    panels.push((
        "kinetic energy".to_string(),
        "energy (mJ)".to_string(),
        vec![
            line(
                "translational",
                pick(&|r| Some(r.kinetic_translational * 1e3)),
                5,
            ),
            line("rotational", pick(&|r| Some(r.kinetic_rotational * 1e3)), 6),
        ],
    ));
    // a panel whose series are all empty cannot be drawn: leave it out
    panels.retain(|(_, _, s)| s.iter().any(|x| !x.points.is_empty()));
    for (_, _, s) in &mut panels {
        s.retain(|x| !x.points.is_empty());
    }
    plot_panels_own_y(
        path,
        &format!("measurement '{name}'"),
        "time t (s)",
        &panels,
    )
}
