//! CSV tables of rod trajectories and contacts.

use std::io;
use std::path::Path;

use super::{first_non_finite, fmt_num, write_atomic, OutputError};

/// State of one rod at one time: one row of the trajectory table.
#[derive(Debug, Clone, PartialEq)]
pub struct RodSample {
    /// Simulation time (s).
    pub time: f64,
    /// Index of the rod.
    pub rod: usize,
    /// Position of the rod's centre of mass (m).
    pub position: [f64; 3],
    /// Orientation as a unit quaternion, components in the order x, y, z, w.
    pub quaternion: [f64; 4],
    /// Linear velocity of the centre of mass (m/s).
    pub linvel: [f64; 3],
    /// Angular velocity (rad/s).
    pub angvel: [f64; 3],
}

/// One contact at one time: one row of the contact table.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactSample {
    /// Simulation time (s).
    pub time: f64,
    /// Name of the first body (e.g. `rod3` or `plane`).
    pub body1: String,
    /// Name of the second body.
    pub body2: String,
    /// Contact configuration (e.g. `end-side`, `side-side`).
    pub pattern: String,
    /// Overlap (penetration depth) of the two bodies (m), positive when overlapping.
    pub overlap: f64,
    /// Magnitude of the normal contact force (N).
    pub normal_force: f64,
    /// Magnitude of the tangential (friction) force (N).
    pub tangential_force: f64,
    /// Contact point in world coordinates (m).
    pub point: [f64; 3],
}

/// Column names of the trajectory table, in order.
pub const TRAJECTORY_HEADER: [&str; 15] = [
    "time_s", "rod", "x_m", "y_m", "z_m", "qx", "qy", "qz", "qw", "vx_m_s", "vy_m_s", "vz_m_s",
    "wx_rad_s", "wy_rad_s", "wz_rad_s",
];

/// Column names of the contact table, in order.
pub const CONTACTS_HEADER: [&str; 10] = [
    "time_s",
    "body1",
    "body2",
    "pattern",
    "overlap_m",
    "normal_force_N",
    "tangential_force_N",
    "px_m",
    "py_m",
    "pz_m",
];

fn csv_error(path: &Path, message: String) -> OutputError {
    OutputError::Csv {
        path: path.to_path_buf(),
        message,
    }
}

/// Writes `records` (already formatted) under `header`, atomically.
fn write_table(path: &Path, header: &[&str], records: Vec<Vec<String>>) -> Result<(), OutputError> {
    write_atomic(path, |w| {
        let mut out = csv::Writer::from_writer(w);
        out.write_record(header).map_err(io::Error::from)?;
        for r in &records {
            out.write_record(r).map_err(io::Error::from)?;
        }
        out.flush()
    })
}

/// Writes the trajectory table: one row per sample, in the order given, under the
/// header
/// `time_s,rod,x_m,y_m,z_m,qx,qy,qz,qw,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s`
/// (SI units: s, m, m/s, rad/s). An empty `rows` gives a header-only file. A
/// non-finite value (NaN, infinity) is an [`OutputError::Csv`] naming the row and
/// column, and nothing is written.
pub fn write_trajectory_csv(path: &Path, rows: &[RodSample]) -> Result<(), OutputError> {
    let mut records = Vec::with_capacity(rows.len());
    for (i, r) in rows.iter().enumerate() {
        let [x, y, z] = r.position;
        let [qx, qy, qz, qw] = r.quaternion;
        let [vx, vy, vz] = r.linvel;
        let [wx, wy, wz] = r.angvel;
        let named = [
            ("time_s", r.time),
            ("x_m", x),
            ("y_m", y),
            ("z_m", z),
            ("qx", qx),
            ("qy", qy),
            ("qz", qz),
            ("qw", qw),
            ("vx_m_s", vx),
            ("vy_m_s", vy),
            ("vz_m_s", vz),
            ("wx_rad_s", wx),
            ("wy_rad_s", wy),
            ("wz_rad_s", wz),
        ];
        if let Some((name, v)) = first_non_finite(&named) {
            return Err(csv_error(
                path,
                format!("row {i} (rod {}, time {} s): {name} is {v}", r.rod, r.time),
            ));
        }
        let mut rec = Vec::with_capacity(15);
        rec.push(fmt_num(r.time));
        rec.push(r.rod.to_string());
        rec.extend(named[1..].iter().map(|(_, v)| fmt_num(*v)));
        records.push(rec);
    }
    write_table(path, &TRAJECTORY_HEADER, records)
}

/// Writes the contact table: one row per contact, in the order given, under the
/// header
/// `time_s,body1,body2,pattern,overlap_m,normal_force_N,tangential_force_N,px_m,py_m,pz_m`
/// (SI units: s, m, N). Names containing commas or quotes are quoted as CSV
/// requires. An empty `rows` gives a header-only file (no contact happened). A
/// non-finite value is an [`OutputError::Csv`] naming the row and column, and
/// nothing is written.
pub fn write_contacts_csv(path: &Path, rows: &[ContactSample]) -> Result<(), OutputError> {
    let mut records = Vec::with_capacity(rows.len());
    for (i, r) in rows.iter().enumerate() {
        let [px, py, pz] = r.point;
        let named = [
            ("time_s", r.time),
            ("overlap_m", r.overlap),
            ("normal_force_N", r.normal_force),
            ("tangential_force_N", r.tangential_force),
            ("px_m", px),
            ("py_m", py),
            ("pz_m", pz),
        ];
        if let Some((name, v)) = first_non_finite(&named) {
            return Err(csv_error(
                path,
                format!(
                    "row {i} ({} / {}, time {} s): {name} is {v}",
                    r.body1, r.body2, r.time
                ),
            ));
        }
        let mut rec = Vec::with_capacity(10);
        rec.push(fmt_num(r.time));
        rec.push(r.body1.clone());
        rec.push(r.body2.clone());
        rec.push(r.pattern.clone());
        rec.extend(named[1..].iter().map(|(_, v)| fmt_num(*v)));
        records.push(rec);
    }
    write_table(path, &CONTACTS_HEADER, records)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::output::{list_dir, test_dir};

    fn rod_sample(i: usize) -> RodSample {
        RodSample {
            time: i as f64 * 0.001,
            rod: i % 3,
            position: [0.01 * i as f64, -0.002, 1e-9],
            quaternion: [0.0, 0.0, 0.0, 1.0],
            linvel: [0.1, 0.0, -0.0],
            angvel: [0.0, 2.5, 0.0],
        }
    }

    fn contact(i: usize) -> ContactSample {
        ContactSample {
            time: 0.5 + i as f64,
            body1: format!("rod{i}"),
            body2: "plane, bottom".to_string(),
            pattern: "end-side".to_string(),
            overlap: 2.0e-6,
            normal_force: 0.35,
            tangential_force: 0.07,
            point: [0.1, 0.0, 0.002],
        }
    }

    #[test]
    fn trajectory_header_and_rows() {
        let dir = test_dir("csv-traj");
        let path = dir.join("traj.csv");
        let rows: Vec<_> = (0..7).map(rod_sample).collect();
        write_trajectory_csv(&path, &rows).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines[0],
            "time_s,rod,x_m,y_m,z_m,qx,qy,qz,qw,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s"
        );
        assert_eq!(lines.len(), 1 + rows.len());
        for l in &lines[1..] {
            assert_eq!(l.split(',').count(), 15, "{l}");
        }
        let f: Vec<f64> = lines[3].split(',').map(|s| s.parse().unwrap()).collect();
        assert_eq!(f[0], 0.002);
        assert_eq!(f[1], 2.0);
        assert_eq!(f[2], 0.02);
        assert_eq!(f[4], 1e-9);
        assert_eq!(list_dir(&dir), vec!["traj.csv"]);
    }

    #[test]
    fn contacts_header_rows_and_quoting() {
        let dir = test_dir("csv-contacts");
        let path = dir.join("contacts.csv");
        let rows: Vec<_> = (0..4).map(contact).collect();
        write_contacts_csv(&path, &rows).unwrap();
        let mut rdr = csv::Reader::from_path(&path).unwrap();
        let header: Vec<String> = rdr.headers().unwrap().iter().map(String::from).collect();
        assert_eq!(header, CONTACTS_HEADER);
        let recs: Vec<csv::StringRecord> = rdr.records().map(|r| r.unwrap()).collect();
        assert_eq!(recs.len(), 4);
        assert_eq!(&recs[1][1], "rod1");
        assert_eq!(&recs[1][2], "plane, bottom");
        assert_eq!(recs[1][5].parse::<f64>().unwrap(), 0.35);
    }

    #[test]
    fn empty_rows_give_header_only() {
        let dir = test_dir("csv-empty");
        let path = dir.join("none.csv");
        write_contacts_csv(&path, &[]).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text.lines().count(), 1);
    }

    #[test]
    fn nan_is_an_error_and_writes_nothing() {
        let dir = test_dir("csv-nan");
        let path = dir.join("traj.csv");
        let mut rows: Vec<_> = (0..3).map(rod_sample).collect();
        rows[2].linvel[1] = f64::NAN;
        let err = write_trajectory_csv(&path, &rows).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("row 2") && msg.contains("vy_m_s"), "{msg}");
        assert!(list_dir(&dir).is_empty());

        let mut c = vec![contact(0)];
        c[0].normal_force = f64::INFINITY;
        let msg = write_contacts_csv(&path, &c).unwrap_err().to_string();
        assert!(msg.contains("normal_force_N"), "{msg}");
        assert!(list_dir(&dir).is_empty());
    }
}
