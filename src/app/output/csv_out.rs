//! CSV tables of rod trajectories and contacts: written whole ([`write_trajectory_csv`],
//! [`write_contacts_csv`]) or as a run goes ([`CsvStream`]).

use std::fmt::Write as _;
use std::fs::{File, OpenOptions};
use std::io::{self, BufWriter, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use super::{first_non_finite, fmt_num, push_num, write_atomic, OutputError};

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
    /// Magnitude of the tangential (friction) force (N); `None` where it is not known (rapier's
    /// default friction solves one constraint per manifold and reports no force at a point),
    /// written as an empty field.
    pub tangential_force: Option<f64>,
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

/// Where a [`CsvStream`] stands: the bytes and rows written so far (header excluded from
/// `rows`). A resumed run cuts its file back to a mark.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct CsvMark {
    /// Bytes, header included.
    pub bytes: u64,
    /// Rows after the header.
    pub rows: u64,
}

/// A CSV table written as a run goes: rows are buffered and reach the file only as whole
/// rows (each row is one write into a buffer that the file receives in whole rows), so the
/// file always ends at the end of a row, whenever the program stops. A non-finite number is
/// an error naming the row and column, and writes nothing.
pub struct CsvStream {
    path: PathBuf,
    out: BufWriter<File>,
    mark: CsvMark,
    line: String,
}

impl std::fmt::Debug for CsvStream {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CsvStream")
            .field("path", &self.path)
            .field("mark", &self.mark)
            .finish()
    }
}

/// The buffer between rows and the file (bytes).
const STREAM_BUFFER: usize = 1 << 16;

impl CsvStream {
    /// A new table with `header` (an existing file is replaced).
    pub fn create(path: &Path, header: &[&str]) -> Result<Self, OutputError> {
        let file = File::create(path).map_err(|e| io_error(path, e))?;
        let mut stream = CsvStream {
            path: path.to_path_buf(),
            out: BufWriter::with_capacity(STREAM_BUFFER, file),
            mark: CsvMark::default(),
            line: String::new(),
        };
        stream.line = header.join(",");
        stream.line.push('\n');
        stream.write_line(false)?;
        Ok(stream)
    }

    /// An existing table, cut back to `mark` (rows written after it are dropped); refused if
    /// the file is shorter than the mark or the mark is not at the end of a row.
    pub fn reopen(path: &Path, mark: CsvMark) -> Result<Self, OutputError> {
        let mut file = match OpenOptions::new().read(true).write(true).open(path) {
            Ok(file) => file,
            Err(e) if e.kind() == io::ErrorKind::NotFound => {
                return Err(csv_error(
                    path,
                    format!(
                        "is missing, but the checkpoint expects it ({} bytes): the folder was \
                         changed after the checkpoint",
                        mark.bytes
                    ),
                ))
            }
            Err(e) => return Err(io_error(path, e)),
        };
        let len = file.metadata().map_err(|e| io_error(path, e))?.len();
        let mut last = [0u8];
        let ends_a_row = mark.bytes > 0
            && mark.bytes <= len
            && file
                .seek(SeekFrom::Start(mark.bytes - 1))
                .and_then(|_| file.read_exact(&mut last))
                .is_ok()
            && last[0] == b'\n';
        if !ends_a_row {
            return Err(csv_error(
                path,
                format!(
                    "holds {len} bytes, but the checkpoint expects a table of {} bytes ending \
                     a row: the folder was changed after the checkpoint",
                    mark.bytes
                ),
            ));
        }
        file.set_len(mark.bytes).map_err(|e| io_error(path, e))?;
        file.seek(SeekFrom::End(0)).map_err(|e| io_error(path, e))?;
        Ok(CsvStream {
            path: path.to_path_buf(),
            out: BufWriter::with_capacity(STREAM_BUFFER, file),
            mark,
            line: String::new(),
        })
    }

    /// Where the table stands (rows still in the buffer included).
    pub fn mark(&self) -> CsvMark {
        self.mark
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Writes the buffered rows to the file; returns the mark.
    pub fn flush(&mut self) -> Result<CsvMark, OutputError> {
        self.out.flush().map_err(|e| io_error(&self.path, e))?;
        Ok(self.mark)
    }

    fn write_line(&mut self, row: bool) -> Result<(), OutputError> {
        self.out
            .write_all(self.line.as_bytes())
            .map_err(|e| io_error(&self.path, e))?;
        self.mark.bytes += self.line.len() as u64;
        self.mark.rows += u64::from(row);
        Ok(())
    }

    /// Appends one row that `fill` writes into an empty line (its fields, comma-separated,
    /// without the newline): for tables whose rows other modules format (energy.csv).
    pub fn write_row(&mut self, fill: impl FnOnce(&mut String)) -> Result<(), OutputError> {
        self.line.clear();
        fill(&mut self.line);
        if self.line.ends_with('\n') {
            self.line.pop();
        }
        if self.line.contains('\n') || self.line.contains("NaN") || self.line.contains("inf") {
            return Err(csv_error(
                &self.path,
                format!(
                    "row {}: not one row of finite numbers: {:?}",
                    self.mark.rows, self.line
                ),
            ));
        }
        self.line.push('\n');
        self.write_line(true)
    }

    /// Appends one trajectory row (see [`write_trajectory_csv`] for the columns).
    pub fn write_trajectory(&mut self, r: &RodSample) -> Result<(), OutputError> {
        let named = trajectory_values(r);
        if let Some((name, v)) = first_non_finite(&named) {
            return Err(csv_error(
                &self.path,
                format!(
                    "row {} (rod {}, time {} s): {name} is {v}",
                    self.mark.rows, r.rod, r.time
                ),
            ));
        }
        self.line.clear();
        push_num(&mut self.line, r.time);
        let _ = write!(self.line, ",{}", r.rod);
        for (_, v) in &named[1..] {
            self.line.push(',');
            push_num(&mut self.line, *v);
        }
        self.line.push('\n');
        self.write_line(true)
    }

    /// Appends one contact row (see [`write_contacts_csv`] for the columns).
    pub fn write_contact(&mut self, r: &ContactSample) -> Result<(), OutputError> {
        let named = contact_values(r);
        if let Some((name, v)) = first_non_finite_given(&named) {
            return Err(csv_error(
                &self.path,
                format!(
                    "row {} ({} / {}, time {} s): {name} is {v}",
                    self.mark.rows, r.body1, r.body2, r.time
                ),
            ));
        }
        self.line.clear();
        push_num(&mut self.line, r.time);
        for text in [&r.body1, &r.body2, &r.pattern] {
            self.line.push(',');
            push_field(&mut self.line, text);
        }
        for (_, v) in &named[1..] {
            self.line.push(',');
            if let Some(v) = v {
                push_num(&mut self.line, *v);
            }
        }
        self.line.push('\n');
        self.write_line(true)
    }
}

/// A text field, quoted as CSV requires when it holds a comma, a quote or a line break.
fn push_field(line: &mut String, text: &str) {
    if text.contains([',', '"', '\n', '\r']) {
        line.push('"');
        line.push_str(&text.replace('"', "\"\""));
        line.push('"');
    } else {
        line.push_str(text);
    }
}

fn io_error(path: &Path, source: io::Error) -> OutputError {
    OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn trajectory_values(r: &RodSample) -> [(&'static str, f64); 14] {
    let [x, y, z] = r.position;
    let [qx, qy, qz, qw] = r.quaternion;
    let [vx, vy, vz] = r.linvel;
    let [wx, wy, wz] = r.angvel;
    [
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
    ]
}

/// The numbers of a contact row, named by their columns; `None` is an empty field.
fn contact_values(r: &ContactSample) -> [(&'static str, Option<f64>); 7] {
    let [px, py, pz] = r.point;
    [
        ("time_s", Some(r.time)),
        ("overlap_m", Some(r.overlap)),
        ("normal_force_N", Some(r.normal_force)),
        ("tangential_force_N", r.tangential_force),
        ("px_m", Some(px)),
        ("py_m", Some(py)),
        ("pz_m", Some(pz)),
    ]
}

/// The first of `values` given and not finite, with its column.
fn first_non_finite_given<'a>(values: &[(&'a str, Option<f64>)]) -> Option<(&'a str, f64)> {
    values
        .iter()
        .find_map(|(name, v)| v.filter(|v| !v.is_finite()).map(|v| (*name, v)))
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
        let named = trajectory_values(r);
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
        let named = contact_values(r);
        if let Some((name, v)) = first_non_finite_given(&named) {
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
        rec.extend(
            named[1..]
                .iter()
                .map(|(_, v)| v.map(fmt_num).unwrap_or_default()),
        );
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
            tangential_force: (i != 1).then_some(0.07),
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
        // an unknown tangential force (row 1) is an empty field, a known one its value
        assert_eq!(&recs[1][6], "");
        assert_eq!(recs[0][6].parse::<f64>().unwrap(), 0.07);
        assert_eq!(recs[1].len(), CONTACTS_HEADER.len());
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
    fn a_stream_writes_the_same_bytes_as_the_whole_table() {
        let dir = test_dir("csv-stream");
        let rows: Vec<_> = (0..9).map(rod_sample).collect();
        let whole = dir.join("whole.csv");
        write_trajectory_csv(&whole, &rows).unwrap();
        let streamed = dir.join("streamed.csv");
        let mut stream = CsvStream::create(&streamed, &TRAJECTORY_HEADER).unwrap();
        for r in &rows[..4] {
            stream.write_trajectory(r).unwrap();
        }
        let mark = stream.flush().unwrap();
        assert_eq!(mark.rows, 4);
        // rows after the mark are dropped on reopening
        for r in &rows[4..6] {
            stream.write_trajectory(r).unwrap();
        }
        stream.flush().unwrap();
        drop(stream);
        let mut stream = CsvStream::reopen(&streamed, mark).unwrap();
        for r in &rows[4..] {
            stream.write_trajectory(r).unwrap();
        }
        stream.flush().unwrap();
        assert_eq!(
            std::fs::read(&whole).unwrap(),
            std::fs::read(&streamed).unwrap()
        );
        // a mark past the end, or not at a row's end, is refused
        let long = CsvMark {
            bytes: mark.bytes + 10_000,
            rows: 99,
        };
        let e = CsvStream::reopen(&streamed, long).unwrap_err().to_string();
        assert!(e.contains("folder was changed"), "{e}");
        let inside = CsvMark {
            bytes: mark.bytes - 3,
            rows: 4,
        };
        assert!(CsvStream::reopen(&streamed, inside).is_err());
        // a table deleted since is named as a changed folder, as a cut one is
        std::fs::remove_file(&streamed).unwrap();
        let e = CsvStream::reopen(&streamed, mark).unwrap_err().to_string();
        assert!(
            e.contains("streamed.csv: is missing") && e.contains("folder was changed"),
            "{e}"
        );
    }

    #[test]
    fn streamed_contacts_match_the_whole_table_and_refuse_nan() {
        let dir = test_dir("csv-stream-contacts");
        let rows: Vec<_> = (0..3).map(contact).collect();
        let whole = dir.join("whole.csv");
        write_contacts_csv(&whole, &rows).unwrap();
        let streamed = dir.join("streamed.csv");
        let mut stream = CsvStream::create(&streamed, &CONTACTS_HEADER).unwrap();
        for r in &rows {
            stream.write_contact(r).unwrap();
        }
        let mut bad = contact(7);
        bad.overlap = f64::NAN;
        let e = stream.write_contact(&bad).unwrap_err().to_string();
        assert!(e.contains("overlap_m") && e.contains("row 3"), "{e}");
        stream.flush().unwrap();
        assert_eq!(
            std::fs::read(&whole).unwrap(),
            std::fs::read(&streamed).unwrap()
        );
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
