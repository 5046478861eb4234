//! `energy.csv` (the energy balance at every sample: kinetic, gravitational, elastic,
//! dissipated, walls' work, inserted and removed, their sum and its closing error) and
//! `energy.png` (its plot), see [`crate::app::output::energy_series`].

use super::super::recorder::{Frame, Recorder};
use super::super::{RunError, RunResult};
use super::{io_error, mark_of, state_of};
use crate::app::output::{plot_energy_balance, push_energy_row, CsvStream, ENERGY_HEADER};
use crate::energy::EnergyBalance;
use crate::world::ContactModel;
use std::path::{Path, PathBuf};

const CSV: &str = "energy.csv";
const PLOT: &str = "energy.png";

/// The energy table and its plot.
pub struct EnergyFile {
    every: u64,
    dir: Option<PathBuf>,
    csv: Option<CsvStream>,
    /// The sum of the first row (J), from which the closing error counts.
    reference: Option<f64>,
}

impl EnergyFile {
    /// A row every `every` steps.
    pub fn new(every: u64) -> Self {
        EnergyFile {
            every,
            dir: None,
            csv: None,
            reference: None,
        }
    }
}

/// The balances of `energy.csv`'s rows (its columns are the terms in order, see
/// [`ENERGY_HEADER`]), for the plot: read back from the file, so a resumed run plots its
/// whole history.
fn read_rows(path: &Path) -> Result<Vec<EnergyBalance>, RunError> {
    let text = std::fs::read_to_string(path).map_err(|e| io_error(path, e))?;
    let mut rows = Vec::new();
    for line in text.lines().skip(1) {
        let v: Vec<f64> = line.split(',').filter_map(|f| f.parse().ok()).collect();
        if v.len() < 13 {
            continue;
        }
        rows.push(EnergyBalance {
            time: v[0],
            translational: v[1],
            rotational: v[2],
            gravitational: v[3],
            normal_elastic: v[4],
            tangential_elastic: v[5],
            rolling_elastic: v[6],
            normal_damping: v[7],
            friction: v[8],
            rolling_resistance: v[9],
            wall_work: v[10],
            inserted: v[11],
            removed: v[12],
        });
    }
    Ok(rows)
}

impl Recorder for EnergyFile {
    fn name(&self) -> &'static str {
        "energy"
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

    fn start(&mut self, dir: Option<&Path>, frame: &Frame) -> Result<(), RunError> {
        // rapier's own contacts keep no ledger: no balance to write
        if let (Some(dir), ContactModel::Paper) = (dir, frame.world.contact_model()) {
            let header = ENERGY_HEADER.trim_end();
            self.csv = Some(CsvStream::create(&dir.join(CSV), &[header])?);
            self.dir = Some(dir.to_path_buf());
        }
        Ok(())
    }

    fn resume(&mut self, dir: &Path, state: &serde_json::Value) -> Result<(), RunError> {
        if state.is_null() {
            return Ok(());
        }
        let path = dir.join(CSV);
        self.csv = Some(CsvStream::reopen(&path, mark_of(state, "csv", &path)?)?);
        self.reference = state_of(state, "reference", &path)?;
        self.dir = Some(dir.to_path_buf());
        Ok(())
    }

    fn sample(&mut self, frame: &Frame) -> Result<(), RunError> {
        let Some(csv) = &mut self.csv else {
            return Ok(());
        };
        let balance = frame.world.energy();
        let reference = *self.reference.get_or_insert(balance.total());
        csv.write_row(|line| push_energy_row(line, &balance, reference))?;
        Ok(())
    }

    fn flush(&mut self) -> Result<serde_json::Value, RunError> {
        match &mut self.csv {
            Some(csv) => {
                Ok(serde_json::json!({ "csv": csv.flush()?, "reference": self.reference }))
            }
            None => Ok(serde_json::Value::Null),
        }
    }

    fn finish(&mut self, _frame: &Frame, result: &mut RunResult) -> Result<(), RunError> {
        self.flush()?;
        if let Some(dir) = &self.dir {
            let rows = read_rows(&dir.join(CSV))?;
            // a run stopped before its second sample (an interrupt, a one-step run) has no
            // change to draw: the table keeps its row, the plot is left out, and the summary
            // says so
            if rows.len() >= 2 {
                plot_energy_balance(&dir.join(PLOT), &rows)?;
            } else {
                result.summary.warnings.push(format!(
                    "{PLOT} not drawn: {CSV} has {} (a plot needs two samples)",
                    if rows.is_empty() { "no row" } else { "one row" }
                ));
            }
        }
        Ok(())
    }
}
