//! Output of simulation results: CSV tables, VTK files for ParaView and PNG plots.
//!
//! Every file is written whole (see [`write_atomic`], [`write_replace`]) or, for the tables a
//! run streams, in whole rows ([`CsvStream`]): a reader never sees a half-written file or
//! row, and a failed write leaves nothing behind.
//!
//! All quantities are SI (metres, seconds, newtons, radians) unless a function says
//! otherwise; plots of rod layouts show millimetres.

mod atomic;
mod csv_out;
mod energy_series;
mod impact_table;
mod network;
mod plot;
mod text;
mod vtk;

use std::path::PathBuf;

pub use atomic::{write_atomic, write_atomic_png, write_replace};
pub use csv_out::{
    write_contacts_csv, write_trajectory_csv, ContactSample, CsvMark, CsvStream, RodSample,
    CONTACTS_HEADER, TRAJECTORY_HEADER,
};
pub use energy_series::{
    energy_header, plot_energy_balance, push_energy_row, ClosingError, EnergySeries, ENERGY_HEADER,
};
pub use impact_table::{
    impact_header, impact_table, push_impact_row, write_impacts_csv, IMPACT_HEADER,
};
pub use network::{ContactNetwork, NetworkLine};
pub use plot::{
    palette, plot_lines, plot_panels, plot_panels_own_y, plot_snapshots, register_fonts,
    RodOutline, Series,
};
pub use vtk::{frame_name, write_vtk_frame, write_vtk_series, RodPose, VtkSeries};

/// Errors of output writing; each names the file it is about.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The file (or its temporary, or its folder) could not be written, or the data
    /// given for it were invalid (then `source` has kind `InvalidInput`).
    #[error("cannot write {path}: {source}")]
    Io {
        /// File that was being written.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// A plot could not be drawn (bad data such as no points or NaN, or a drawing error).
    #[error("cannot draw {path}: {message}")]
    Plot {
        /// PNG file that was being drawn.
        path: PathBuf,
        /// What was wrong.
        message: String,
    },
    /// A CSV table could not be written (bad data such as NaN, or an encoding error).
    #[error("csv {path}: {message}")]
    Csv {
        /// CSV file that was being written.
        path: PathBuf,
        /// What was wrong.
        message: String,
    },
}

/// Formats a number for text files (CSV, VTK): shortest text that reads back to the
/// same `f64` (a zero as `0`, whatever its sign); plain decimal for ordinary magnitudes,
/// exponent form for very small or very large ones (e.g. `1.5e-9`), so that values never
/// turn into long runs of zeros.
pub(crate) fn fmt_num(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".to_string() // not "-0": the sign of a zero is rounding, not data
    } else if !v.is_finite() || (1e-5..1e15).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Appends `v` formatted as [`fmt_num`] does, without allocating.
pub(crate) fn push_num(s: &mut String, v: f64) {
    use std::fmt::Write as _;
    let a = v.abs();
    let _ = if v == 0.0 {
        write!(s, "0") // as fmt_num
    } else if !v.is_finite() || (1e-5..1e15).contains(&a) {
        write!(s, "{v}")
    } else {
        write!(s, "{v:e}")
    };
}

/// Returns the name of the first non-finite value among `values`, if any.
pub(crate) fn first_non_finite<'a>(values: &[(&'a str, f64)]) -> Option<(&'a str, f64)> {
    values.iter().copied().find(|(_, v)| !v.is_finite())
}

/// A fresh, empty folder for one test (under the system temporary folder).
#[cfg(test)]
pub(crate) fn test_dir(name: &str) -> PathBuf {
    // inside the build's target folder (beside the test binary), not the system temporary
    // folder; the same name each run, so that nothing accumulates
    let target = std::env::current_exe()
        .ok()
        .and_then(|exe| Some(exe.parent()?.parent()?.join("test-tmp")))
        .unwrap_or_else(std::env::temp_dir);
    let dir = target.join(format!("rapier-rods-output-test-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create test folder");
    dir
}

/// Names of the entries of a folder, sorted.
#[cfg(test)]
pub(crate) fn list_dir(dir: &std::path::Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("read test folder")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip() {
        for v in [
            0.0, 1.0, -2.5, 0.117, 1e-9, 3.3e-12, 1.0e20, 12345.678, -0.0,
        ] {
            let s = fmt_num(v);
            assert_eq!(s.parse::<f64>().unwrap(), v, "{s}");
            assert!(s.len() < 25, "{s}");
        }
        // a zero is written without its sign, in both writers
        let mut pushed = String::new();
        push_num(&mut pushed, -0.0);
        assert_eq!((fmt_num(-0.0).as_str(), pushed.as_str()), ("0", "0"));
    }

    #[test]
    fn non_finite_is_named() {
        assert_eq!(first_non_finite(&[("a", 1.0), ("b", 2.0)]), None);
        let (name, v) = first_non_finite(&[("a", 1.0), ("b", f64::NAN)]).unwrap();
        assert_eq!(name, "b");
        assert!(v.is_nan());
    }
}
