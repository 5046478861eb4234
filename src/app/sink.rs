//! Sinks: rods whose centre enters a region are taken out of the world
//! ([`RodWorld::remove_rod`]: the other rods keep their indices), and counted with their
//! mass. [`Sink::apply`] runs every step without allocating once its buffer has grown; the
//! running totals are sampled into a series at an interval ([`Sink::record`]) for
//! [`crate::app::measure::flow_rate`], and written whole to a CSV.

use crate::app::measure::FlowSample;
use crate::app::output::{fmt_num, write_atomic, OutputError};
use crate::app::region::Region;
use crate::error::DemError;
use crate::pipeline::RodHandle;
use crate::world::RodWorld;
use std::path::Path;

/// A sink, as written in scene files. Default `interval`: none (no series kept).
///
/// ```json
/// { "region": { "box": { "min": [0.6, -1, -1], "max": [1, 1, 1] } }, "interval": 0.01 }
/// ```
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SinkSpec {
    /// A name for the output files (`sink_<name>.csv`); absent: `sink<index>`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Rods whose centre is inside are removed.
    pub region: Region,
    /// Interval (s) at which the totals are sampled into the series; absent: no series.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interval: Option<f64>,
}

/// A sink's state in a checkpoint ([`Sink::state`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SinkState {
    /// Rods removed.
    pub count: u64,
    /// Their mass (kg).
    pub mass: f64,
    /// The samples: time (s), count, mass (kg).
    pub series: Vec<[f64; 3]>,
    /// The next sample's index.
    pub due: u64,
}

/// A sink in a run.
#[derive(Clone, Debug)]
pub struct Sink {
    region: Region,
    interval: Option<f64>,
    /// Rods removed so far.
    pub count: u64,
    /// Their mass (kg).
    pub mass: f64,
    doomed: Vec<(RodHandle, f64)>,
    series: Vec<FlowSample>,
    /// Samples due so far: sample k is due at `k interval`.
    due: u64,
}

impl SinkSpec {
    /// The sink; field names start with `what`.
    pub fn sink(&self, what: &str) -> Result<Sink, DemError> {
        let region = self.region.checked(&format!("{what}.region"))?;
        if let Some(dt) = self.interval {
            if !(dt > 0.0 && dt.is_finite()) {
                return Err(DemError::invalid(
                    format!("{what}.interval"),
                    dt,
                    "must be a positive time in seconds",
                ));
            }
        }
        Ok(Sink::new(region, self.interval))
    }
}

impl Sink {
    /// A sink over a checked region, sampling its totals every `interval` seconds (if any).
    pub fn new(region: Region, interval: Option<f64>) -> Self {
        Sink {
            region,
            interval,
            count: 0,
            mass: 0.0,
            doomed: Vec::new(),
            series: Vec::new(),
            due: 0,
        }
    }

    /// Removes the rods whose centre is inside; returns how many.
    pub fn apply(&mut self, world: &mut RodWorld) -> Result<usize, DemError> {
        self.doomed.clear();
        for (h, shape, mat) in world.dem.present_rods() {
            if let Some(rb) = world.physics.bodies.get(h.body) {
                if self.region.contains(rb.position().translation) {
                    self.doomed
                        .push((h, shape.mass(world.dem.materials()[mat].density)));
                }
            }
        }
        for &(h, m) in &self.doomed {
            world.remove_rod(h)?;
            self.count += 1;
            self.mass += m;
        }
        Ok(self.doomed.len())
    }

    /// Appends the totals at `time` (s) to the series if a sample is due (every `interval`
    /// from time 0); whether it did.
    pub fn record(&mut self, time: f64) -> bool {
        let Some(dt) = self.interval else {
            return false;
        };
        let slack = 1e-9 * dt;
        if time < self.due as f64 * dt - slack {
            return false;
        }
        self.series.push(FlowSample {
            time,
            count: self.count as f64,
            mass: self.mass,
        });
        // a late call takes one sample and skips to the next due time after `time`
        while self.due as f64 * dt <= time + slack {
            self.due += 1;
        }
        true
    }

    /// What a resumed run needs: the totals, the samples and the next sample's index.
    pub fn state(&self) -> SinkState {
        SinkState {
            count: self.count,
            mass: self.mass,
            series: self
                .series
                .iter()
                .map(|s| [s.time, s.count, s.mass])
                .collect(),
            due: self.due,
        }
    }

    /// Continues from a [`Sink::state`].
    pub fn set_state(&mut self, state: &SinkState) {
        self.count = state.count;
        self.mass = state.mass;
        self.series = state
            .series
            .iter()
            .map(|&[time, count, mass]| FlowSample { time, count, mass })
            .collect();
        self.due = state.due;
    }

    /// The totals sampled so far.
    pub fn series(&self) -> &[FlowSample] {
        &self.series
    }

    /// Writes the series as CSV, whole: `time_s,count,mass_kg,mass_rate_kg_s`, the rate being
    /// the removed mass's increase since the previous sample over the time between them
    /// ([`mass_rates`]; empty on the first row).
    pub fn write_csv(&self, path: &Path) -> Result<(), OutputError> {
        let series = &self.series;
        write_atomic(path, |out| {
            writeln!(out, "time_s,count,mass_kg,mass_rate_kg_s")?;
            for (s, (_, rate)) in series.iter().zip(mass_rates(series)) {
                writeln!(
                    out,
                    "{},{},{},{}",
                    fmt_num(s.time),
                    s.count,
                    fmt_num(s.mass),
                    rate.map(fmt_num).unwrap_or_default()
                )?;
            }
            Ok(())
        })
    }
}

/// Each sample's time (s) and the mass flow rate (kg/s) since the previous sample, `None` for
/// the first (and for a sample at the same time as the previous one).
pub fn mass_rates(series: &[FlowSample]) -> impl Iterator<Item = (f64, Option<f64>)> + '_ {
    series.iter().enumerate().map(|(k, s)| {
        let rate = k
            .checked_sub(1)
            .map(|j| &series[j])
            .filter(|p| s.time > p.time)
            .map(|p| (s.mass - p.mass) / (s.time - p.time));
        (s.time, rate)
    })
}
