//! VTK files of rod configurations for ParaView.
//!
//! Each rod is a line cell between the two end points of its axis (the centres of
//! its hemispherical caps); the point data `radius` lets ParaView's Tube filter
//! ("Vary Radius: By Absolute Scalar") draw the cylinders.

use std::fmt::Write as _;
use std::io;
use std::path::{Path, PathBuf};

use super::{first_non_finite, fmt_num, write_atomic, OutputError};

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
}

fn invalid(path: &Path, message: String) -> OutputError {
    OutputError::Io {
        path: path.to_path_buf(),
        source: io::Error::new(io::ErrorKind::InvalidInput, message),
    }
}

/// The two axis end points of every rod, after checking the data.
fn end_points(path: &Path, rods: &[RodPose]) -> Result<Vec<[[f64; 3]; 2]>, OutputError> {
    if rods.is_empty() {
        return Err(invalid(path, "no rods in the frame".to_string()));
    }
    let mut ends = Vec::with_capacity(rods.len());
    for (i, r) in rods.iter().enumerate() {
        let [cx, cy, cz] = r.center;
        let [ax, ay, az] = r.axis;
        let named = [
            ("center x", cx),
            ("center y", cy),
            ("center z", cz),
            ("axis x", ax),
            ("axis y", ay),
            ("axis z", az),
            ("half_length", r.half_length),
            ("radius", r.radius),
        ];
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
        let h = r.half_length / n;
        ends.push([
            [cx - ax * h, cy - ay * h, cz - az * h],
            [cx + ax * h, cy + ay * h, cz + az * h],
        ]);
    }
    Ok(ends)
}

/// Text of a legacy VTK (ASCII POLYDATA) file.
fn legacy_text(time: f64, rods: &[RodPose], ends: &[[[f64; 3]; 2]]) -> String {
    let n = rods.len();
    let mut s = String::with_capacity(128 + n * 120);
    let _ = writeln!(s, "# vtk DataFile Version 3.0");
    let _ = writeln!(s, "rapier-rods rods at t = {} s", fmt_num(time));
    let _ = writeln!(s, "ASCII");
    let _ = writeln!(s, "DATASET POLYDATA");
    let _ = writeln!(s, "FIELD FieldData 1");
    let _ = writeln!(s, "time 1 1 double");
    let _ = writeln!(s, "{}", fmt_num(time));
    let _ = writeln!(s, "POINTS {} double", 2 * n);
    for e in ends {
        for p in e {
            let _ = writeln!(s, "{} {} {}", fmt_num(p[0]), fmt_num(p[1]), fmt_num(p[2]));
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
        let v = fmt_num(r.radius);
        let _ = writeln!(s, "{v} {v}");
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
    s
}

/// Text of the same frame as VTK XML PolyData (`.vtp`, ASCII), which ParaView's
/// `.pvd` collection reader can open (it opens XML files only).
fn xml_text(time: f64, rods: &[RodPose], ends: &[[[f64; 3]; 2]]) -> String {
    let n = rods.len();
    let mut s = String::with_capacity(512 + n * 140);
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
        let v = fmt_num(r.radius);
        let _ = write!(s, "{v} {v} ");
    }
    let _ = writeln!(s, "</DataArray>");
    let _ = writeln!(s, "      </PointData>");
    let _ = writeln!(s, "      <CellData Scalars=\"fixed\">");
    let _ = write!(
        s,
        "        <DataArray type=\"Int32\" Name=\"fixed\" format=\"ascii\">"
    );
    for r in rods {
        let _ = write!(s, "{} ", u8::from(r.fixed));
    }
    let _ = writeln!(s, "</DataArray>");
    let _ = write!(
        s,
        "        <DataArray type=\"Int32\" Name=\"rod\" format=\"ascii\">"
    );
    for i in 0..n {
        let _ = write!(s, "{i} ");
    }
    let _ = writeln!(s, "</DataArray>");
    let _ = writeln!(s, "      </CellData>");
    let _ = writeln!(s, "      <Points>");
    let _ = writeln!(
        s,
        "        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">"
    );
    for e in ends {
        for p in e {
            let _ = writeln!(s, "{} {} {}", fmt_num(p[0]), fmt_num(p[1]), fmt_num(p[2]));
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
    s
}

fn write_text(path: &Path, text: &str) -> Result<(), OutputError> {
    write_atomic(path, |w| w.write_all(text.as_bytes()))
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
/// (0 free, 1 fixed) and `rod` (index in `rods`). Field data: `time` (s). In
/// ParaView, apply Tube with "Vary Radius: By Absolute Scalar" on `radius`
/// (caps are flat, not hemispherical). An empty `rods`, a non-finite value, a
/// zero axis or a non-positive radius is an error, and nothing is written.
pub fn write_vtk_frame(path: &Path, time: f64, rods: &[RodPose]) -> Result<(), OutputError> {
    check_time(path, time)?;
    let ends = end_points(path, rods)?;
    write_text(path, &legacy_text(time, rods, &ends))
}

/// Writes a time series of frames into `dir` (created if missing).
///
/// Files written: `frame_0000.vtk`, `frame_0001.vtk`, ... (legacy VTK, as
/// [`write_vtk_frame`]); the same frames as VTK XML PolyData `frame_0000.vtp`, ...;
/// `rods.pvd`, a ParaView collection (XML, one `DataSet` per frame with its
/// `timestep` in s) referencing the `.vtp` frames, because ParaView's `.pvd`
/// reader opens XML files only; and `rods.vtk.series`, a ParaView file-series
/// description (JSON) giving the time of each legacy `.vtk` frame. Open either
/// `rods.pvd` or `rods.vtk.series` in ParaView to get the animation with true
/// times. All frames are checked before anything is written; each file is
/// written atomically.
pub fn write_vtk_series(dir: &Path, frames: &[(f64, Vec<RodPose>)]) -> Result<(), OutputError> {
    if frames.is_empty() {
        return Err(invalid(dir, "no frames to write".to_string()));
    }
    let mut all_ends = Vec::with_capacity(frames.len());
    for (k, (time, rods)) in frames.iter().enumerate() {
        let name = dir.join(frame_name(k, "vtk"));
        check_time(&name, *time)?;
        all_ends.push(end_points(&name, rods)?);
    }
    std::fs::create_dir_all(dir).map_err(|source| OutputError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut pvd = String::new();
    let _ = writeln!(pvd, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        pvd,
        "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">"
    );
    let _ = writeln!(pvd, "  <Collection>");
    let mut series = String::from("{\n  \"file-series-version\" : \"1.0\",\n  \"files\" : [\n");
    for (k, ((time, rods), ends)) in frames.iter().zip(&all_ends).enumerate() {
        let legacy = frame_name(k, "vtk");
        let xml = frame_name(k, "vtp");
        write_text(&dir.join(&legacy), &legacy_text(*time, rods, ends))?;
        write_text(&dir.join(&xml), &xml_text(*time, rods, ends))?;
        let _ = writeln!(
            pvd,
            "    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{xml}\"/>",
            fmt_num(*time)
        );
        let sep = if k + 1 < frames.len() { "," } else { "" };
        let _ = writeln!(
            series,
            "    {{ \"name\" : \"{legacy}\", \"time\" : {} }}{sep}",
            fmt_num(*time)
        );
    }
    let _ = writeln!(pvd, "  </Collection>");
    let _ = writeln!(pvd, "</VTKFile>");
    series.push_str("  ]\n}\n");
    write_text(&dir.join("rods.vtk.series"), &series)?;
    write_text(&pvd_path(dir), &pvd)
}

fn frame_name(k: usize, ext: &str) -> String {
    format!("frame_{k:04}.{ext}")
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
                center: [0.01 * i as f64, 0.0, 0.002],
                axis: [1.0, 0.0, 0.0],
                half_length: 0.0565,
                radius: 0.002,
                fixed: i == 0,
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
