//! Reading `trajectory.csv` back into frames: one per sample time, every rod's position,
//! orientation and speed.

use crate::app::output::TRAJECTORY_HEADER;
use std::path::Path;

/// Every rod at one sample time.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Simulated time (s).
    pub time: f64,
    /// Centre of each rod (m), rod order.
    pub positions: Vec<[f64; 3]>,
    /// Orientation of each rod, unit quaternion `[x, y, z, w]`.
    pub quaternions: Vec<[f64; 4]>,
    /// Speed of each rod's centre (m/s).
    pub speeds: Vec<f64>,
}

/// Reads the frames of `path` for `rods` rods. Rows of one time form a frame, which must
/// hold every rod `0..rods` once; times must increase from frame to frame. The error names
/// the line and the column at fault (the caller adds the file).
pub fn read_trajectory(path: &Path, rods: usize) -> Result<Vec<Frame>, String> {
    // Flexible, so that a short row gets this reader's message with its line.
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .from_path(path)
        .map_err(|e| e.to_string())?;
    let header = reader.headers().map_err(|e| e.to_string())?;
    if header.iter().ne(TRAJECTORY_HEADER) {
        return Err(format!(
            "line 1: the header is `{}`, expected `{}`",
            header.iter().collect::<Vec<_>>().join(","),
            TRAJECTORY_HEADER.join(",")
        ));
    }
    let mut frames: Vec<Frame> = Vec::new();
    // Which rods the frame being read has, and the line it started on.
    let mut seen = vec![false; rods];
    let mut frame_line = 0;
    for record in reader.records() {
        let record = record.map_err(|e| e.to_string())?;
        let line = record.position().map_or(0, |p| p.line());
        if record.len() != TRAJECTORY_HEADER.len() {
            return Err(format!(
                "line {line}: {} fields, expected {}",
                record.len(),
                TRAJECTORY_HEADER.len()
            ));
        }
        let number = |k: usize| -> Result<f64, String> {
            let text = record.get(k).unwrap_or("");
            text.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    format!(
                        "line {line}: {} = {text:?} is not a finite number",
                        TRAJECTORY_HEADER[k]
                    )
                })
        };
        let time = number(0)?;
        let rod_text = record.get(1).unwrap_or("");
        let rod: usize = rod_text
            .parse()
            .map_err(|_| format!("line {line}: rod = {rod_text:?} is not a rod index"))?;
        if rod >= rods {
            return Err(format!(
                "line {line}: rod = {rod}, but geometry.json has {rods} rods (0 to {})",
                rods.saturating_sub(1)
            ));
        }
        let v: Vec<f64> = (2..15).map(number).collect::<Result<_, _>>()?;
        let starts_frame = frames.last().is_none_or(|f| f.time != time);
        if starts_frame {
            if let Some(last) = frames.last() {
                check_complete(&seen, last.time, frame_line)?;
                if time < last.time {
                    return Err(format!(
                        "line {line}: time_s = {time} comes after {} (times must increase)",
                        last.time
                    ));
                }
            }
            frames.push(Frame {
                time,
                positions: vec![[0.0; 3]; rods],
                quaternions: vec![[0.0, 0.0, 0.0, 1.0]; rods],
                speeds: vec![0.0; rods],
            });
            seen.fill(false);
            frame_line = line;
        }
        if std::mem::replace(&mut seen[rod], true) {
            return Err(format!(
                "line {line}: rod {rod} appears twice at time_s = {time}"
            ));
        }
        let q = [v[3], v[4], v[5], v[6]];
        let norm = q.iter().map(|c| c * c).sum::<f64>().sqrt();
        if (norm - 1.0).abs() > 1e-6 {
            return Err(format!(
                "line {line}: the quaternion (qx, qy, qz, qw) = {q:?} has length {norm}, not 1"
            ));
        }
        let frame = frames.last_mut().expect("a frame was just started");
        frame.positions[rod] = [v[0], v[1], v[2]];
        frame.quaternions[rod] = q;
        frame.speeds[rod] = (v[7] * v[7] + v[8] * v[8] + v[9] * v[9]).sqrt();
    }
    let Some(last) = frames.last() else {
        return Err("no rows after the header: nothing to replay".to_string());
    };
    check_complete(&seen, last.time, frame_line)?;
    Ok(frames)
}

fn check_complete(seen: &[bool], time: f64, line: u64) -> Result<(), String> {
    match seen.iter().position(|s| !s) {
        Some(missing) => Err(format!(
            "the frame at time_s = {time} (from line {line}) has no row for rod {missing}"
        )),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::output::test_dir;

    const HEADER: &str =
        "time_s,rod,x_m,y_m,z_m,qx,qy,qz,qw,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s\n";

    fn read(name: &str, rows: &str, rods: usize) -> Result<Vec<Frame>, String> {
        let dir = test_dir(name);
        let path = dir.join("trajectory.csv");
        std::fs::write(&path, format!("{HEADER}{rows}")).unwrap();
        let result = read_trajectory(&path, rods);
        std::fs::remove_dir_all(&dir).unwrap();
        result
    }

    #[test]
    fn rows_become_frames() {
        let rows = "0,1,1,2,3,0,0,0,1,3,4,0,0,0,0\n\
                    0,0,0.5,0,0,0,0,0,1,0,0,0,0,0,0\n\
                    0.01,0,0.6,0,0,0,0,0.6,0.8,0,0,1,0,0,0\n\
                    0.01,1,1,2,3,0,0,0,1,0,0,0,0,0,0\n";
        let frames = read("frames-ok", rows, 2).unwrap();
        assert_eq!(frames.len(), 2);
        assert_eq!(frames[0].positions, vec![[0.5, 0.0, 0.0], [1.0, 2.0, 3.0]]);
        assert_eq!(frames[0].speeds, vec![0.0, 5.0]);
        assert_eq!(frames[1].time, 0.01);
        assert_eq!(frames[1].quaternions[0], [0.0, 0.0, 0.6, 0.8]);
    }

    #[test]
    fn faults_name_the_line_and_column() {
        let ok = "0,0,0,0,0,0,0,0,1,0,0,0,0,0,0\n";
        let cases = [
            ("0,0,0,0,nan,0,0,0,1,0,0,0,0,0,0\n", "line 2: z_m = \"nan\""),
            ("0,2,0,0,0,0,0,0,1,0,0,0,0,0,0\n", "line 2: rod = 2, but"),
            ("0,x,0,0,0,0,0,0,1,0,0,0,0,0,0\n", "line 2: rod = \"x\""),
            ("0,0,0,0,0,0,0,0,2,0,0,0,0,0,0\n", "line 2: the quaternion"),
        ];
        for (rows, expected) in cases {
            let e = read("frames-bad", rows, 2).unwrap_err();
            assert!(e.starts_with(expected), "{e}");
        }
        let e = read("frames-missing", &format!("{ok}{ok}"), 2).unwrap_err();
        assert!(e.contains("line 3: rod 0 appears twice"), "{e}");
        let e = read("frames-gap", ok, 2).unwrap_err();
        assert!(e.contains("has no row for rod 1"), "{e}");
        let later = "1,0,0,0,0,0,0,0,1,0,0,0,0,0,0\n";
        let e = read("frames-order", &format!("{later}{ok}"), 1).unwrap_err();
        assert!(e.contains("line 3: time_s = 0 comes after 1"), "{e}");
        let e = read("frames-empty", "", 1).unwrap_err();
        assert!(e.contains("no rows"), "{e}");
        let e = read("frames-short", "0,0,1\n", 1).unwrap_err();
        assert!(e.starts_with("line 2: 3 fields, expected 15"), "{e}");
    }
}
