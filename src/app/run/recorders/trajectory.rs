//! `trajectory.csv` (every rod's pose and velocities at every sample) and `x_history.png`
//! (x of every rod against time, as in the paper's Fig 10).

use super::super::compare::plot_x_history;
use super::super::recorder::{Frame, Recorder};
use super::super::{RunError, RunResult};
use super::{io_error, mark_of, mark_value};
use crate::app::output::{CsvStream, RodSample, TRAJECTORY_HEADER};
use std::path::{Path, PathBuf};

const CSV: &str = "trajectory.csv";
const PLOT: &str = "x_history.png";

/// The trajectory table and the x history.
pub struct Trajectory {
    every: u64,
    title: String,
    dir: Option<PathBuf>,
    csv: Option<CsvStream>,
    times: Vec<f64>,
    x: Vec<Vec<f64>>,
}

impl Trajectory {
    /// Samples every `every` steps; `title` heads the plot.
    pub fn new(every: u64, title: String) -> Self {
        Trajectory {
            every,
            title,
            dir: None,
            csv: None,
            times: Vec::new(),
            x: Vec::new(),
        }
    }

    /// Reads the x history back from the table (cut at the checkpoint): the numbers are
    /// written in their shortest exact form, so they read back to the same bits.
    fn reload_history(&mut self, path: &Path) -> Result<(), RunError> {
        let text = std::fs::read_to_string(path).map_err(|e| io_error(path, e))?;
        for line in text.lines().skip(1) {
            let mut fields = line.split(',');
            let (Some(t), Some(rod), Some(x)) = (fields.next(), fields.next(), fields.next())
            else {
                continue;
            };
            let (Ok(t), Ok(rod), Ok(x)) =
                (t.parse::<f64>(), rod.parse::<usize>(), x.parse::<f64>())
            else {
                continue;
            };
            if self.times.last() != Some(&t) {
                self.times.push(t);
            }
            if rod >= self.x.len() {
                self.x.resize(rod + 1, Vec::new());
            }
            self.x[rod].push(x);
        }
        Ok(())
    }
}

impl Recorder for Trajectory {
    fn name(&self) -> &'static str {
        "trajectory"
    }

    fn files(&self) -> Vec<PathBuf> {
        vec![CSV.into(), PLOT.into()]
    }

    fn interval(&self) -> u64 {
        self.every
    }

    fn at_end(&self) -> bool {
        true
    }

    fn start(&mut self, dir: Option<&Path>, _frame: &Frame) -> Result<(), RunError> {
        if let Some(dir) = dir {
            self.csv = Some(CsvStream::create(&dir.join(CSV), &TRAJECTORY_HEADER)?);
            self.dir = Some(dir.to_path_buf());
        }
        Ok(())
    }

    fn resume(&mut self, dir: &Path, state: &serde_json::Value) -> Result<(), RunError> {
        let path = dir.join(CSV);
        let csv = CsvStream::reopen(&path, mark_of(state, "csv", &path)?)?;
        self.reload_history(&path)?;
        self.csv = Some(csv);
        self.dir = Some(dir.to_path_buf());
        Ok(())
    }

    fn sample(&mut self, frame: &Frame) -> Result<(), RunError> {
        self.times.push(frame.time);
        for (i, (h, _, _)) in frame.world.dem.rods().enumerate() {
            if !frame.rods.present[i] {
                continue;
            }
            let rb = frame.world.rod_body(h);
            let (p, q) = (rb.translation(), *rb.rotation());
            if i >= self.x.len() {
                self.x.resize(i + 1, Vec::new());
            }
            self.x[i].push(p.x);
            if let Some(csv) = &mut self.csv {
                csv.write_trajectory(&RodSample {
                    time: frame.time,
                    rod: i,
                    position: p.to_array(),
                    quaternion: [q.x, q.y, q.z, q.w],
                    linvel: rb.linvel().to_array(),
                    angvel: rb.angvel().to_array(),
                })?;
            }
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<serde_json::Value, RunError> {
        match &mut self.csv {
            Some(csv) => Ok(mark_value("csv", csv.flush()?)),
            None => Ok(serde_json::Value::Null),
        }
    }

    fn finish(&mut self, frame: &Frame, result: &mut RunResult) -> Result<(), RunError> {
        self.flush()?;
        // rods that joined later have shorter histories: the plot shows those present
        // from the first sample
        let n = self.times.len();
        result.times = self.times.clone();
        result.x = self.x.iter().filter(|xs| xs.len() == n).cloned().collect();
        result.fixed = frame.rods.fixed[..result.x.len().min(frame.rods.fixed.len())].to_vec();
        if let Some(dir) = &self.dir {
            if !result.times.is_empty() && !result.x.is_empty() {
                plot_x_history(&dir.join(PLOT), result, &self.title)?;
            }
        }
        Ok(())
    }
}
