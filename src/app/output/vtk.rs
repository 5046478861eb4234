//! VTK files of rod configurations for ParaView.
//!
//! Each rod is a line cell between the two end points of its axis (the centres of
//! its hemispherical caps); the point data `radius` lets ParaView's Tube filter
//! ("Vary Radius: By Absolute Scalar") draw the cylinders. Per rod (cell data): `fixed`,
//! `rod` (index), `contacts` (how many contacts it has), and the vectors `velocity` (m/s),
//! `angular_velocity` (rad/s), `axis` (unit), `force` and `torque` (N, N m: the sum of its
//! DEM contact forces, about its centre).
//!
//! A run writes its frames one by one as it goes ([`VtkSeries`]): each frame file is
//! written whole (temporary name, then rename), and the collections that list them
//! (`rods.pvd`, `rods.vtk.series`) are rewritten whenever the run flushes its outputs (at
//! checkpoints and at the end), so they list exactly the frames written up to then.

use std::fmt::Write as _;
use std::io;
use std::path::{Path, PathBuf};

use super::{first_non_finite, fmt_num, push_num, write_atomic, write_replace, OutputError};

/// One rod for drawing or export.
#[derive(Debug, Clone, PartialEq)]
pub struct RodPose {
    /// Centre of the rod (m).
    pub center: [f64; 3],
    /// Direction of the rod axis (unit vector; a non-unit vector is normalised).
    pub axis: [f64; 3],
    /// Half of the length of the cylindrical part, without the caps (m).
    pub half_length: f64,
    /// Radius of the cylinder and of its hemispherical caps (m).
    pub radius: f64,
    /// Whether the rod is fixed (static) rather than free.
    pub fixed: bool,
    /// Velocity of the centre (m/s).
    pub velocity: [f64; 3],
    /// Angular velocity (rad/s).
    pub angular_velocity: [f64; 3],
    /// Sum of the contact forces on the rod (N).
    pub force: [f64; 3],
    /// Sum of the contact torques on the rod about its centre (N m).
    pub torque: [f64; 3],
    /// Number of contacts the rod has.
    pub contacts: u32,
}

impl RodPose {
    /// A rod at rest with no contact.
    pub fn at_rest(center: [f64; 3], axis: [f64; 3], half_length: f64, radius: f64) -> Self {
        RodPose {
            center,
            axis,
            half_length,
            radius,
            fixed: false,
            velocity: [0.0; 3],
            angular_velocity: [0.0; 3],
            force: [0.0; 3],
            torque: [0.0; 3],
            contacts: 0,
        }
    }
}

fn invalid(path: &Path, message: String) -> OutputError {
    OutputError::Io {
        path: path.to_path_buf(),
        source: io::Error::new(io::ErrorKind::InvalidInput, message),
    }
}

/// The two axis end points and the unit axis of every rod, after checking the data.
fn end_points(path: &Path, rods: &[RodPose]) -> Result<Vec<Ends>, OutputError> {
    if rods.is_empty() {
        return Err(invalid(path, "no rods in the frame".to_string()));
    }
    let mut ends = Vec::with_capacity(rods.len());
    for (i, r) in rods.iter().enumerate() {
        let [cx, cy, cz] = r.center;
        let [ax, ay, az] = r.axis;
        let mut named = vec![
            ("center x", cx),
            ("center y", cy),
            ("center z", cz),
            ("axis x", ax),
            ("axis y", ay),
            ("axis z", az),
            ("half_length", r.half_length),
            ("radius", r.radius),
        ];
        for (name, v) in [
            ("velocity", r.velocity),
            ("angular_velocity", r.angular_velocity),
            ("force", r.force),
            ("torque", r.torque),
        ] {
            named.extend(v.iter().map(|c| (name, *c)));
        }
        if let Some((name, v)) = first_non_finite(&named) {
            return Err(invalid(path, format!("rod {i}: {name} is {v}")));
        }
        if r.half_length < 0.0 || r.radius <= 0.0 {
            return Err(invalid(
                path,
                format!(
                    "rod {i}: half_length {} m and radius {} m must be >= 0 and > 0",
                    r.half_length, r.radius
                ),
            ));
        }
        let n = (ax * ax + ay * ay + az * az).sqrt();
        if !n.is_finite() || n <= 1e-12 {
            return Err(invalid(path, format!("rod {i}: axis has zero length")));
        }
        let unit = [ax / n, ay / n, az / n];
        let h = r.half_length;
        ends.push(Ends {
            points: [
                [cx - unit[0] * h, cy - unit[1] * h, cz - unit[2] * h],
                [cx + unit[0] * h, cy + unit[1] * h, cz + unit[2] * h],
            ],
            unit,
        });
    }
    Ok(ends)
}

/// A rod's axis end points and unit axis.
struct Ends {
    points: [[f64; 3]; 2],
    unit: [f64; 3],
}

fn push_triple(s: &mut String, v: [f64; 3], end: &str) {
    push_num(s, v[0]);
    s.push(' ');
    push_num(s, v[1]);
    s.push(' ');
    push_num(s, v[2]);
    s.push_str(end);
}

/// The per-rod vectors, by name.
fn vectors<'a>(rods: &'a [RodPose], ends: &'a [Ends]) -> [(&'static str, Vec<[f64; 3]>); 5] {
    [
        ("velocity", rods.iter().map(|r| r.velocity).collect()),
        (
            "angular_velocity",
            rods.iter().map(|r| r.angular_velocity).collect(),
        ),
        ("axis", ends.iter().map(|e| e.unit).collect()),
        ("force", rods.iter().map(|r| r.force).collect()),
        ("torque", rods.iter().map(|r| r.torque).collect()),
    ]
}

/// Text of a legacy VTK (ASCII POLYDATA) file.
fn legacy_text(s: &mut String, time: f64, rods: &[RodPose], ends: &[Ends]) {
    let n = rods.len();
    s.clear();
    let _ = writeln!(s, "# vtk DataFile Version 3.0");
    let _ = writeln!(s, "rapier-rods rods at t = {} s", fmt_num(time));
    let _ = writeln!(s, "ASCII");
    let _ = writeln!(s, "DATASET POLYDATA");
    let _ = writeln!(s, "FIELD FieldData 1");
    let _ = writeln!(s, "time 1 1 double");
    let _ = writeln!(s, "{}", fmt_num(time));
    let _ = writeln!(s, "POINTS {} double", 2 * n);
    for e in ends {
        for p in e.points {
            push_triple(s, p, "\n");
        }
    }
    let _ = writeln!(s, "LINES {} {}", n, 3 * n);
    for i in 0..n {
        let _ = writeln!(s, "2 {} {}", 2 * i, 2 * i + 1);
    }
    let _ = writeln!(s, "POINT_DATA {}", 2 * n);
    let _ = writeln!(s, "SCALARS radius double 1");
    let _ = writeln!(s, "LOOKUP_TABLE default");
    for r in rods {
        push_num(s, r.radius);
        s.push(' ');
        push_num(s, r.radius);
        s.push('\n');
    }
    let _ = writeln!(s, "CELL_DATA {n}");
    let _ = writeln!(s, "SCALARS fixed int 1");
    let _ = writeln!(s, "LOOKUP_TABLE default");
    for r in rods {
        let _ = writeln!(s, "{}", u8::from(r.fixed));
    }
    let _ = writeln!(s, "SCALARS rod int 1");
    let _ = writeln!(s, "LOOKUP_TABLE default");
    for i in 0..n {
        let _ = writeln!(s, "{i}");
    }
    let _ = writeln!(s, "SCALARS contacts int 1");
    let _ = writeln!(s, "LOOKUP_TABLE default");
    for r in rods {
        let _ = writeln!(s, "{}", r.contacts);
    }
    for (name, values) in vectors(rods, ends) {
        let _ = writeln!(s, "VECTORS {name} double");
        for v in values {
            push_triple(s, v, "\n");
        }
    }
}

/// Text of the same frame as VTK XML PolyData (`.vtp`, ASCII), which ParaView's
/// `.pvd` collection reader can open (it opens XML files only).
fn xml_text(s: &mut String, time: f64, rods: &[RodPose], ends: &[Ends]) {
    let n = rods.len();
    s.clear();
    let _ = writeln!(s, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        s,
        "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">"
    );
    let _ = writeln!(s, "  <PolyData>");
    let _ = writeln!(s, "    <FieldData>");
    let _ = writeln!(
        s,
        "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{}</DataArray>",
        fmt_num(time)
    );
    let _ = writeln!(s, "    </FieldData>");
    let _ = writeln!(
        s,
        "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"{n}\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">",
        2 * n
    );
    let _ = writeln!(s, "      <PointData Scalars=\"radius\">");
    let _ = write!(
        s,
        "        <DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">"
    );
    for r in rods {
        push_num(s, r.radius);
        s.push(' ');
        push_num(s, r.radius);
        s.push(' ');
    }
    let _ = writeln!(s, "</DataArray>");
    let _ = writeln!(s, "      </PointData>");
    let _ = writeln!(s, "      <CellData Scalars=\"fixed\" Vectors=\"velocity\">");
    let ints = |s: &mut String, name: &str, values: &mut dyn Iterator<Item = u32>| {
        let _ = write!(
            s,
            "        <DataArray type=\"Int32\" Name=\"{name}\" format=\"ascii\">"
        );
        for v in values {
            let _ = write!(s, "{v} ");
        }
        let _ = writeln!(s, "</DataArray>");
    };
    ints(s, "fixed", &mut rods.iter().map(|r| u32::from(r.fixed)));
    ints(s, "rod", &mut (0..n as u32));
    ints(s, "contacts", &mut rods.iter().map(|r| r.contacts));
    for (name, values) in vectors(rods, ends) {
        let _ = write!(
            s,
            "        <DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"3\" format=\"ascii\">"
        );
        for v in values {
            push_triple(s, v, " ");
        }
        let _ = writeln!(s, "</DataArray>");
    }
    let _ = writeln!(s, "      </CellData>");
    let _ = writeln!(s, "      <Points>");
    let _ = writeln!(
        s,
        "        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">"
    );
    for e in ends {
        for p in e.points {
            push_triple(s, p, "\n");
        }
    }
    let _ = writeln!(s, "        </DataArray>");
    let _ = writeln!(s, "      </Points>");
    let _ = writeln!(s, "      <Lines>");
    let _ = write!(
        s,
        "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">"
    );
    for i in 0..2 * n {
        let _ = write!(s, "{i} ");
    }
    let _ = writeln!(s, "</DataArray>");
    let _ = write!(
        s,
        "        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">"
    );
    for i in 1..=n {
        let _ = write!(s, "{} ", 2 * i);
    }
    let _ = writeln!(s, "</DataArray>");
    let _ = writeln!(s, "      </Lines>");
    let _ = writeln!(s, "    </Piece>");
    let _ = writeln!(s, "  </PolyData>");
    let _ = writeln!(s, "</VTKFile>");
}

fn check_time(path: &Path, time: f64) -> Result<(), OutputError> {
    if time.is_finite() {
        Ok(())
    } else {
        Err(invalid(path, format!("time is {time}")))
    }
}

/// Writes one frame as a legacy VTK file (ASCII `POLYDATA`).
///
/// Each rod is a `LINES` cell between its two axis end points
/// (`center ± half_length·axis`, m), so the file has `2·rods.len()` points and
/// `rods.len()` lines. Point data: `radius` (m, scalars). Cell data: `fixed`
/// (0 free, 1 fixed), `rod` (index in `rods`), `contacts`, and the vectors `velocity`,
/// `angular_velocity`, `axis`, `force`, `torque`. Field data: `time` (s). In
/// ParaView, apply Tube with "Vary Radius: By Absolute Scalar" on `radius`
/// (caps are flat, not hemispherical). An empty `rods`, a non-finite value, a
/// zero axis or a non-positive radius is an error, and nothing is written.
pub fn write_vtk_frame(path: &Path, time: f64, rods: &[RodPose]) -> Result<(), OutputError> {
    check_time(path, time)?;
    let ends = end_points(path, rods)?;
    let mut text = String::new();
    legacy_text(&mut text, time, rods, &ends);
    write_atomic(path, |w| w.write_all(text.as_bytes()))
}

/// A time series of frames written one at a time into a folder: `frame_0000.vtk`,
/// `frame_0001.vtk`, ... (legacy VTK, as [`write_vtk_frame`]); the same frames as VTK XML
/// PolyData `frame_0000.vtp`, ...; `rods.pvd`, a ParaView collection (XML, one `DataSet`
/// per frame with its `timestep` in s) referencing the `.vtp` frames, because ParaView's
/// `.pvd` reader opens XML files only; and `rods.vtk.series`, a ParaView file-series
/// description (JSON) giving the time of each legacy `.vtk` frame. Open either `rods.pvd`
/// or `rods.vtk.series` in ParaView to get the animation with true times.
///
/// Each frame is checked, then written whole without an fsync ([`write_replace`]); the
/// two collections are rewritten atomically by [`VtkSeries::write_collections`].
#[derive(Debug)]
pub struct VtkSeries {
    dir: PathBuf,
    times: Vec<f64>,
    text: String,
}

impl VtkSeries {
    /// A new series in `dir` (created if missing), with no frame yet.
    pub fn create(dir: &Path) -> Result<Self, OutputError> {
        std::fs::create_dir_all(dir).map_err(|source| OutputError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        Ok(VtkSeries {
            dir: dir.to_path_buf(),
            times: Vec::new(),
            text: String::new(),
        })
    }

    /// The series of `dir` as it stood with the frames at `times`: later frames (and
    /// temporaries) are deleted and the collections rewritten. Refused if a frame of
    /// `times` is missing.
    pub fn reopen(dir: &Path, times: Vec<f64>) -> Result<Self, OutputError> {
        for k in 0..times.len() {
            for ext in ["vtk", "vtp"] {
                let path = dir.join(frame_name(k, ext));
                if !path.is_file() {
                    return Err(invalid(
                        &path,
                        "missing: the folder was changed after the checkpoint".to_string(),
                    ));
                }
            }
        }
        let entries = std::fs::read_dir(dir).map_err(|source| OutputError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            let later = frame_index(&name).is_some_and(|k| k >= times.len());
            if later || (name.starts_with(".frame_") && name.contains(".tmp")) {
                std::fs::remove_file(entry.path()).map_err(|source| OutputError::Io {
                    path: entry.path(),
                    source,
                })?;
            }
        }
        let series = VtkSeries {
            dir: dir.to_path_buf(),
            times,
            text: String::new(),
        };
        series.write_collections()?;
        Ok(series)
    }

    /// The times of the frames written (s).
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Writes the next frame (checked first: nothing is written for a bad one).
    pub fn write_frame(&mut self, time: f64, rods: &[RodPose]) -> Result<(), OutputError> {
        let k = self.times.len();
        let legacy = self.dir.join(frame_name(k, "vtk"));
        check_time(&legacy, time)?;
        let ends = end_points(&legacy, rods)?;
        legacy_text(&mut self.text, time, rods, &ends);
        write_replace(&legacy, |w| w.write_all(self.text.as_bytes()))?;
        xml_text(&mut self.text, time, rods, &ends);
        let xml = self.dir.join(frame_name(k, "vtp"));
        write_replace(&xml, |w| w.write_all(self.text.as_bytes()))?;
        self.times.push(time);
        Ok(())
    }

    /// Rewrites `rods.pvd` and `rods.vtk.series` to list every frame written.
    pub fn write_collections(&self) -> Result<(), OutputError> {
        let mut pvd = String::new();
        let _ = writeln!(pvd, "<?xml version=\"1.0\"?>");
        let _ = writeln!(
            pvd,
            "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">"
        );
        let _ = writeln!(pvd, "  <Collection>");
        let mut series = String::from("{\n  \"file-series-version\" : \"1.0\",\n  \"files\" : [\n");
        for (k, time) in self.times.iter().enumerate() {
            let _ = writeln!(
                pvd,
                "    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>",
                fmt_num(*time),
                frame_name(k, "vtp")
            );
            let sep = if k + 1 < self.times.len() { "," } else { "" };
            let _ = writeln!(
                series,
                "    {{ \"name\" : \"{}\", \"time\" : {} }}{sep}",
                frame_name(k, "vtk"),
                fmt_num(*time)
            );
        }
        let _ = writeln!(pvd, "  </Collection>");
        let _ = writeln!(pvd, "</VTKFile>");
        series.push_str("  ]\n}\n");
        write_atomic(&self.dir.join("rods.vtk.series"), |w| {
            w.write_all(series.as_bytes())
        })?;
        write_atomic(&pvd_path(&self.dir), |w| w.write_all(pvd.as_bytes()))
    }
}

/// Writes a whole time series of frames into `dir` (created if missing), as [`VtkSeries`]
/// does: all frames are checked before anything is written.
pub fn write_vtk_series(dir: &Path, frames: &[(f64, Vec<RodPose>)]) -> Result<(), OutputError> {
    if frames.is_empty() {
        return Err(invalid(dir, "no frames to write".to_string()));
    }
    for (k, (time, rods)) in frames.iter().enumerate() {
        let name = dir.join(frame_name(k, "vtk"));
        check_time(&name, *time)?;
        end_points(&name, rods)?;
    }
    let mut series = VtkSeries::create(dir)?;
    for (time, rods) in frames {
        series.write_frame(*time, rods)?;
    }
    series.write_collections()
}

/// The name of frame `k`.
pub fn frame_name(k: usize, ext: &str) -> String {
    format!("frame_{k:04}.{ext}")
}

/// The index of a frame file's name (`frame_0012.vtp` -> 12).
fn frame_index(name: &str) -> Option<usize> {
    let stem = name
        .strip_prefix("frame_")?
        .strip_suffix(".vtk")
        .or_else(|| name.strip_prefix("frame_")?.strip_suffix(".vtp"))?;
    stem.parse().ok()
}

fn pvd_path(dir: &Path) -> PathBuf {
    dir.join("rods.pvd")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::output::{list_dir, test_dir};

    fn rods(n: usize) -> Vec<RodPose> {
        (0..n)
            .map(|i| RodPose {
                fixed: i == 0,
                velocity: [0.1 * i as f64, 0.0, -0.5],
                contacts: i as u32,
                ..RodPose::at_rest(
                    [0.01 * i as f64, 0.0, 0.002],
                    [1.0, 0.0, 0.0],
                    0.0565,
                    0.002,
                )
            })
            .collect()
    }

    /// Value after `keyword` on the line that starts with it.
    fn count_after(text: &str, keyword: &str) -> usize {
        let line = text
            .lines()
            .find(|l| l.starts_with(keyword))
            .unwrap_or_else(|| panic!("no {keyword} line"));
        line.split_whitespace().nth(1).unwrap().parse().unwrap()
    }

    #[test]
    fn frame_structure_matches_rods() {
        let dir = test_dir("vtk-frame");
        let path = dir.join("f.vtk");
        let r = rods(5);
        write_vtk_frame(&path, 0.25, &r).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "# vtk DataFile Version 3.0");
        assert_eq!(lines[2], "ASCII");
        assert_eq!(lines[3], "DATASET POLYDATA");
        assert_eq!(count_after(&text, "POINTS "), 10);
        assert_eq!(count_after(&text, "LINES "), 5);
        assert_eq!(count_after(&text, "POINT_DATA "), 10);
        assert_eq!(count_after(&text, "CELL_DATA "), 5);
        assert!(text.contains("SCALARS radius double 1"));
        assert!(text.contains("SCALARS fixed int 1"));
        assert!(text.contains("time 1 1 double\n0.25\n"));
        // Point lines: between POINTS and LINES.
        let p = lines.iter().position(|l| l.starts_with("POINTS")).unwrap();
        let l = lines.iter().position(|l| l.starts_with("LINES")).unwrap();
        assert_eq!(l - p - 1, 10);
        let first: Vec<f64> = lines[p + 1]
            .split_whitespace()
            .map(|s| s.parse().unwrap())
            .collect();
        assert!((first[0] + 0.0565).abs() < 1e-12);
        assert_eq!(lines[l + 1], "2 0 1");
        assert_eq!(lines[l + 5], "2 8 9");
        assert_eq!(list_dir(&dir), vec!["f.vtk"]);
    }

    #[test]
    fn bad_frames_are_errors() {
        let dir = test_dir("vtk-bad");
        let path = dir.join("f.vtk");
        assert!(write_vtk_frame(&path, 0.0, &[]).is_err());
        let mut r = rods(3);
        r[1].center[2] = f64::NAN;
        let msg = write_vtk_frame(&path, 0.0, &r).unwrap_err().to_string();
        assert!(msg.contains("rod 1") && msg.contains("center z"), "{msg}");
        let mut r = rods(2);
        r[0].axis = [0.0; 3];
        assert!(write_vtk_frame(&path, 0.0, &r).is_err());
        assert!(write_vtk_frame(&path, f64::NAN, &rods(1)).is_err());
        assert!(list_dir(&dir).is_empty());
    }

    #[test]
    fn series_writes_frames_and_collections() {
        let dir = test_dir("vtk-series").join("out");
        let frames: Vec<(f64, Vec<RodPose>)> =
            (0..3).map(|k| (k as f64 * 0.125, rods(4))).collect();
        write_vtk_series(&dir, &frames).unwrap();
        assert_eq!(
            list_dir(&dir),
            vec![
                "frame_0000.vtk",
                "frame_0000.vtp",
                "frame_0001.vtk",
                "frame_0001.vtp",
                "frame_0002.vtk",
                "frame_0002.vtp",
                "rods.pvd",
                "rods.vtk.series"
            ]
        );
        let pvd = std::fs::read_to_string(dir.join("rods.pvd")).unwrap();
        assert_eq!(pvd.matches("<DataSet ").count(), 3);
        assert!(pvd.contains("timestep=\"0.25\""));
        assert!(pvd.contains("file=\"frame_0002.vtp\""));
        let series = std::fs::read_to_string(dir.join("rods.vtk.series")).unwrap();
        assert_eq!(series.matches("\"name\"").count(), 3);
        assert!(series.contains("\"frame_0001.vtk\", \"time\" : 0.125 }"));
        let vtp = std::fs::read_to_string(dir.join("frame_0001.vtp")).unwrap();
        assert!(vtp.contains("NumberOfPoints=\"8\""));
        assert!(vtp.contains("NumberOfLines=\"4\""));
        assert!(vtp.contains(">2 4 6 8 </DataArray>"));
    }

    #[test]
    fn frames_hold_the_rod_fields() {
        let dir = test_dir("vtk-fields");
        let mut r = rods(3);
        r[2].axis = [0.0, 0.0, 2.0];
        r[1].force = [0.0, 0.0, 1.5];
        write_vtk_series(&dir, &[(0.5, r)]).unwrap();
        let vtk = std::fs::read_to_string(dir.join("frame_0000.vtk")).unwrap();
        let after = |name: &str| -> Vec<String> {
            let lines: Vec<&str> = vtk.lines().collect();
            let at = lines.iter().position(|l| l.starts_with(name)).unwrap();
            lines[at + 1..at + 4]
                .iter()
                .map(|s| s.to_string())
                .collect()
        };
        assert_eq!(
            after("VECTORS velocity double"),
            ["0 0 -0.5", "0.1 0 -0.5", "0.2 0 -0.5"]
        );
        // the axis is written as a unit vector
        assert_eq!(after("VECTORS axis double")[2], "0 0 1");
        assert_eq!(after("VECTORS force double")[1], "0 0 1.5");
        assert!(vtk.contains("SCALARS contacts int 1\nLOOKUP_TABLE default\n0\n1\n2\n"));
        let vtp = std::fs::read_to_string(dir.join("frame_0000.vtp")).unwrap();
        for name in ["velocity", "angular_velocity", "axis", "force", "torque"] {
            assert!(
                vtp.contains(&format!("Name=\"{name}\" NumberOfComponents=\"3\"")),
                "{name}"
            );
        }
        assert!(vtp.contains("Name=\"contacts\" format=\"ascii\">0 1 2 </DataArray>"));
    }

    #[test]
    fn a_reopened_series_drops_later_frames() {
        let dir = test_dir("vtk-reopen").join("out");
        let mut series = VtkSeries::create(&dir).unwrap();
        for k in 0..5 {
            series.write_frame(k as f64 * 0.1, &rods(2)).unwrap();
        }
        series.write_collections().unwrap();
        let times = series.times()[..3].to_vec();
        drop(series);
        let series = VtkSeries::reopen(&dir, times).unwrap();
        assert_eq!(series.times().len(), 3);
        assert_eq!(
            list_dir(&dir),
            [
                "frame_0000.vtk",
                "frame_0000.vtp",
                "frame_0001.vtk",
                "frame_0001.vtp",
                "frame_0002.vtk",
                "frame_0002.vtp",
                "rods.pvd",
                "rods.vtk.series"
            ]
        );
        let pvd = std::fs::read_to_string(dir.join("rods.pvd")).unwrap();
        assert_eq!(pvd.matches("<DataSet ").count(), 3);
        std::fs::remove_file(dir.join("frame_0001.vtp")).unwrap();
        assert!(VtkSeries::reopen(&dir, vec![0.0, 0.1, 0.2]).is_err());
    }

    #[test]
    fn bad_series_writes_nothing() {
        let dir = test_dir("vtk-series-bad");
        let out = dir.join("out");
        assert!(write_vtk_series(&out, &[]).is_err());
        let mut frames: Vec<(f64, Vec<RodPose>)> = (0..3).map(|k| (k as f64, rods(2))).collect();
        frames[2].1[1].radius = f64::INFINITY;
        let msg = write_vtk_series(&out, &frames).unwrap_err().to_string();
        assert!(
            msg.contains("frame_0002.vtk") && msg.contains("radius"),
            "{msg}"
        );
        assert!(list_dir(&dir).is_empty());
    }
}
