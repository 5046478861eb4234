//! `energy.csv`: the energy balance of a run as a time series (see [`crate::energy`] for
//! the terms and why their sum is constant), the balance's closing error, and its plot.
//!
//! One row per sample: `time_s`, the time the terms describe (the positions of the last
//! step's contacts, [`RodWorld::contact_time`]), every term of [`EnergyBalance`] in its
//! order (`translational_J` ... `removed_J`), their sum `total_J` and `closing_error_J`, the
//! sum less its value at the first row. Stored and
//! dissipated energies are positive; the gravitational energy is `-m g·x` (zero at the
//! origin), so only its changes mean anything.

use std::path::Path;

use super::text::{push_number, push_numbers};
use super::{palette, plot_panels_own_y, OutputError, Series};
use crate::energy::EnergyBalance;
use crate::world::RodWorld;

/// The header line of `energy.csv` (with its newline).
pub const ENERGY_HEADER: &str = "time_s,translational_J,rotational_J,gravitational_J,\
normal_elastic_J,tangential_elastic_J,rolling_elastic_J,normal_damping_J,friction_J,\
rolling_resistance_J,wall_work_J,inserted_J,removed_J,total_J,closing_error_J\n";

/// The header line of `energy.csv` (with its newline).
pub fn energy_header() -> &'static str {
    ENERGY_HEADER
}

/// Appends one row (with its newline) for `balance`; `reference` is the total of the first
/// row (J), from which `closing_error` is counted. Allocates nothing beyond `out`'s growth.
pub fn push_energy_row(out: &mut String, balance: &EnergyBalance, reference: f64) {
    push_number(out, balance.time);
    for (_, value) in balance.terms() {
        out.push(',');
        push_number(out, value);
    }
    let total = balance.total();
    out.push(',');
    push_numbers(out, &[total, total - reference], ',');
    out.push('\n');
}

/// How far the balance strayed over a run: the largest `|total - total₀|` and, as its
/// scale, the largest change of any term from its first value. Changes, not values: the
/// gravitational energy's zero is arbitrary.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ClosingError {
    /// Largest `|total - total₀|` over the rows (J).
    pub worst: f64,
    /// Time of that row (s).
    pub worst_time: f64,
    /// Largest `|term - term₀|` of any term over the rows (J).
    pub largest_term: f64,
    /// Rows seen.
    pub rows: u64,
}

impl ClosingError {
    /// `worst / largest_term`: the criterion "constant to within 1% of the largest term"
    /// is `ratio() <= 0.01`. NaN before any term changed.
    pub fn ratio(&self) -> f64 {
        self.worst / self.largest_term
    }

    /// Takes in one row, `first` being the first row's balance.
    pub fn add(&mut self, balance: &EnergyBalance, first: &EnergyBalance) {
        let error = (balance.total() - first.total()).abs();
        if error > self.worst || self.rows == 0 {
            self.worst = error;
            self.worst_time = balance.time;
        }
        for ((_, value), (_, start)) in balance.terms().iter().zip(first.terms().iter()) {
            self.largest_term = self.largest_term.max((value - start).abs());
        }
        self.rows += 1;
    }

    /// The closing error of a whole series (the first row is the reference).
    pub fn of(rows: &[EnergyBalance]) -> Self {
        let mut closing = ClosingError::default();
        if let Some(first) = rows.first() {
            for row in rows {
                closing.add(row, first);
            }
        }
        closing
    }
}

/// The energy series of one run: remembers the first row's balance, so that each row's
/// `closing_error` and the run's [`ClosingError`] follow as rows are written.
#[derive(Clone, Debug, Default)]
pub struct EnergySeries {
    first: Option<EnergyBalance>,
    closing: ClosingError,
}

impl EnergySeries {
    /// A series with no row yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends the row of `world`'s balance now ([`RodWorld::energy`]) to `out` and returns
    /// that balance (to keep for [`plot_energy_balance`]).
    pub fn push_row(&mut self, out: &mut String, world: &RodWorld) -> EnergyBalance {
        let balance = world.energy();
        self.push_balance(out, &balance);
        balance
    }

    /// Appends the row of `balance`.
    pub fn push_balance(&mut self, out: &mut String, balance: &EnergyBalance) {
        let first = *self.first.get_or_insert(*balance);
        self.closing.add(balance, &first);
        push_energy_row(out, balance, first.total());
    }

    /// The closing error of the rows so far.
    pub fn closing(&self) -> ClosingError {
        self.closing
    }
}

/// Draws `path` (PNG), two panels against time: the change of every term since the first
/// row that changes at all, and the closing error `total - total₀` on its own scale.
/// Energies in mJ (the error in µJ) below 1 J of change, else in J (mJ).
///
/// Errors (nothing is written): fewer than two rows, or a non-finite value.
pub fn plot_energy_balance(path: &Path, rows: &[EnergyBalance]) -> Result<(), OutputError> {
    let (Some(first), true) = (rows.first(), rows.len() >= 2) else {
        return Err(OutputError::Plot {
            path: path.to_path_buf(),
            message: format!("an energy plot needs two rows or more, got {}", rows.len()),
        });
    };
    let closing = ClosingError::of(rows);
    let (scale, unit) = if closing.largest_term.max(closing.worst) < 1.0 {
        (1e3, "mJ")
    } else {
        (1.0, "J")
    };
    let mut series = Vec::new();
    for (k, (name, start)) in first.terms().iter().enumerate() {
        let points: Vec<(f64, f64)> = rows
            .iter()
            .map(|row| (row.time, scale * (row.terms()[k].1 - start)))
            .collect();
        // a run where nothing changes (every rod fixed) still gets its plot: a flat line
        let nothing_changes = closing.largest_term == 0.0;
        if (k == 0 && nothing_changes) || points.iter().any(|p| p.1 != 0.0) {
            let color = palette(series.len());
            series.push(Series {
                label: name.replace('_', " "),
                points,
                color,
                dashed: false,
            });
        }
    }
    let error = Series {
        label: String::new(),
        points: rows
            .iter()
            .map(|row| (row.time, 1e3 * scale * (row.total() - first.total())))
            .collect(),
        color: (0, 0, 0),
        dashed: false,
    };
    let title = if closing.ratio().is_finite() {
        format!(
            "energy balance: closing error {:.3}% of the largest term",
            100.0 * closing.ratio()
        )
    } else {
        format!(
            "energy balance: no term changed, closing error {:.3e} J",
            closing.worst
        )
    };
    let error_unit = if scale == 1.0 { "mJ" } else { "µJ" };
    let panels = [
        (
            "the terms".to_string(),
            format!("change since the start ({unit})"),
            series,
        ),
        (
            "closing error: total - total₀".to_string(),
            format!("closing error ({error_unit})"),
            vec![error],
        ),
    ];
    plot_panels_own_y(path, &title, "time (s)", &panels)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::prelude::*;

    const G: f64 = 9.81;

    /// The column `name` of every row of `csv`.
    fn column(csv: &str, name: &str) -> Vec<f64> {
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let k = header.iter().position(|h| *h == name).expect(name);
        lines
            .map(|l| l.split(',').nth(k).unwrap().parse().unwrap())
            .collect()
    }

    /// A brass ball of radius `r` spinning at `spin` (rad/s) about x, falling from rest at
    /// height `height` (m) with no wall below, sampled every 1000 steps of 1 µs for 0.1 s.
    fn falling_ball(r: f64, height: f64, spin: f64) -> (String, f64, ClosingError) {
        let materials = MaterialSet::paper();
        let brass = materials.id("brass").unwrap();
        let mut world = RodWorld::new(materials);
        world.set_gravity(Vector::new(0.0, 0.0, -G)).unwrap();
        let ball = world
            .insert_rod(
                RodBuilder::new(r, 0.0, brass)
                    .translation(Vector::new(0.01, -0.02, height))
                    .angvel(Vector::new(spin, 0.0, 0.0)),
            )
            .unwrap();
        world.set_time_step(1e-6).unwrap();
        let mass = world.rod_body(ball).mass();
        let mut series = EnergySeries::new();
        let mut csv = energy_header().to_string();
        for step in 1..=100_000 {
            world.step();
            if step % 1000 == 0 {
                series.push_row(&mut csv, &world);
            }
        }
        (csv, mass, series.closing())
    }

    #[test]
    fn free_fall_trades_m_g_h_for_half_m_v_squared() {
        let (r, height, spin) = (2e-3, 0.5, 30.0);
        let (csv, m, closing) = falling_ball(r, height, spin);
        let times = column(&csv, "time_s");
        let kinetic = column(&csv, "translational_J");
        let gravitational = column(&csv, "gravitational_J");
        let rotational = column(&csv, "rotational_J");
        let error = column(&csv, "closing_error_J");
        assert_eq!(times.len(), 100);
        for k in 0..times.len() {
            let t = times[k];
            // symplectic Euler starts its half-step velocities at v(Δt) rather than
            // v(Δt/2): off the exact fall by Δt/t, first order
            let tolerance = 1e-4 + 2.0 * 1e-6 / t;
            // v = g t, fallen ½ g t²: ½ m v² = m g (h - z)
            let half_m_v2 = 0.5 * m * (G * t).powi(2);
            assert!(
                (kinetic[k] - half_m_v2).abs() < tolerance * half_m_v2,
                "t {t}: K {} vs ½ m v² {half_m_v2}",
                kinetic[k]
            );
            let z = height - 0.5 * G * t * t;
            let m_g_z = m * G * z;
            assert!(
                (gravitational[k] - m_g_z).abs() < tolerance * m * G * (height - z),
                "t {t}: U {} vs m g z {m_g_z}",
                gravitational[k]
            );
            // a sphere: I = 2/5 m r², spinning freely at constant ω
            let spin_energy = 0.2 * m * r * r * spin * spin;
            assert!((rotational[k] - spin_energy).abs() < 1e-9 * spin_energy);
            assert!(error[k].abs() < 1e-9 * m * G * height, "{}", error[k]);
        }
        let fallen = m * G * 0.5 * G * times[99].powi(2);
        assert!(
            (closing.largest_term - fallen).abs() < 1e-3 * fallen,
            "{closing:?}"
        );
        assert!(closing.ratio() < 1e-9, "{closing:?}");
    }

    #[test]
    fn the_header_names_every_column_of_a_row() {
        let mut row = String::new();
        let balance = EnergyBalance {
            time: 0.5,
            translational: 2.0,
            wall_work: 1.0,
            ..Default::default()
        };
        push_energy_row(&mut row, &balance, 0.25);
        let header: Vec<&str> = ENERGY_HEADER.trim_end().split(',').collect();
        let values: Vec<&str> = row.trim_end().split(',').collect();
        assert_eq!(header.len(), values.len());
        // total = K - wall work = 1 J, the error from 0.25 J is 0.75 J
        assert_eq!(
            values[header.iter().position(|h| *h == "total_J").unwrap()],
            "1"
        );
        assert_eq!(values[header.len() - 1], "0.75");
        assert!(row.ends_with('\n'));
    }

    #[test]
    fn the_closing_error_is_the_worst_drift_over_the_largest_change() {
        let at = |time, translational, friction| EnergyBalance {
            time,
            translational,
            friction,
            ..Default::default()
        };
        // 4 J of kinetic energy go, 3.9 J appear as friction: 0.1 J lost of 4 J, 2.5%
        let rows = [at(0.0, 4.0, 0.0), at(1.0, 2.0, 2.0), at(2.0, 0.0, 3.9)];
        let closing = ClosingError::of(&rows);
        assert!((closing.worst - 0.1).abs() < 1e-12 && closing.worst_time == 2.0);
        assert!((closing.ratio() - 0.025).abs() < 1e-12, "{closing:?}");
        let dir = super::super::test_dir("energy-plot");
        let png = dir.join("energy.png");
        plot_energy_balance(&png, &rows).unwrap();
        assert!(std::fs::metadata(&png).unwrap().len() > 1000);
        assert!(plot_energy_balance(&png, &rows[..1]).is_err());
        // nothing moves: still a plot
        let still = [at(0.0, 0.0, 0.0), at(1.0, 0.0, 0.0)];
        plot_energy_balance(&dir.join("still.png"), &still).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
