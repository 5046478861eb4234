//! Synthetic measurements for checking a calibration: positions of chosen rods taken from a
//! run's `trajectory.csv` at every sample, with seeded Gaussian noise added, written in the
//! measurement format of [`super::measured`] (`time,rod,x[,y,z]`).

use crate::app::output::{fmt_num, write_atomic};
use crate::app::sweep::metrics::{Trajectory, TrajectoryColumns};
use crate::app::sweep::SweepError;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use std::path::Path;

/// Writes `out`: for each rod of `rods` and each sample of `trajectory` (a trajectory CSV
/// with the default column names), the columns `axes` (of `x_m`, `y_m`, `z_m`) plus a normal
/// draw of standard deviation `noise_sd` (m) from ChaCha8 seeded with `seed`.
pub fn write_measurement(
    trajectory: &Path,
    rods: &[usize],
    axes: &[&str],
    noise_sd: f64,
    seed: u64,
    out: &Path,
) -> Result<usize, SweepError> {
    let bad = |message: String| SweepError::File {
        path: trajectory.to_path_buf(),
        message,
    };
    let normal = Normal::new(0.0, noise_sd).map_err(|e| bad(format!("noise {noise_sd}: {e}")))?;
    let columns: Vec<String> = axes.iter().map(|a| format!("{a}_m")).collect();
    let table =
        Trajectory::read(trajectory, &TrajectoryColumns::default(), &columns).map_err(bad)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut text = format!("time,rod,{}\n", axes.join(","));
    let mut rows = 0;
    for &rod in rods {
        let series: Vec<(&[f64], &[f64])> = columns
            .iter()
            .map(|c| table.series(rod, c))
            .collect::<Result<_, _>>()
            .map_err(bad)?;
        for k in 0..series[0].0.len() {
            let mut line = format!("{},{rod}", fmt_num(series[0].0[k]));
            for (_, values) in &series {
                line.push_str(&format!(
                    ",{}",
                    fmt_num(values[k] + normal.sample(&mut rng))
                ));
            }
            text.push_str(&line);
            text.push('\n');
            rows += 1;
        }
    }
    write_atomic(out, |w| w.write_all(text.as_bytes()))?;
    Ok(rows)
}
