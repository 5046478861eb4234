//! Reading `trajectory.csv` back into frames: one per sample time, every rod's position,
//! orientation and speed, and which rods the frame has (a run's rods may come and go: a pour
//! inserts them, a sink removes them, and a sample writes rows for the rods present).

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
    /// Whether each rod has a row at this time. An absent rod's position, quaternion and speed
    /// are zeros (the quaternion too: no rotation is all zeros).
    pub present: Vec<bool>,
}

impl Frame {
    /// The frame at `time` (s) of `rods` rods, none of them present.
    pub fn empty(time: f64, rods: usize) -> Self {
        Frame {
            time,
            positions: vec![[0.0; 3]; rods],
            quaternions: vec![[0.0; 4]; rods],
            speeds: vec![0.0; rods],
            present: vec![false; rods],
        }
    }
}

/// Adds to `frames` a frame without rods at the first and the last sample of each stretch in
/// `empty_samples` (s, `geometry.json`'s field): no sample writes a row without a rod, so the
/// trajectory has no frame there, and the page would otherwise slide from the rods before the
/// stretch to those after it. Times that `frames` already has are left as they are.
pub fn add_empty_frames(frames: &mut Vec<Frame>, empty_samples: &[[f64; 2]], rods: usize) {
    let mut times: Vec<f64> = empty_samples.iter().flatten().copied().collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    // the trajectory's frames are in time order: looked up, not scanned
    let from_trajectory = frames.len();
    for time in times {
        let known = frames[..from_trajectory]
            .binary_search_by(|f| f.time.total_cmp(&time))
            .is_ok();
        if !known {
            frames.push(Frame::empty(time, rods));
        }
    }
    frames.sort_by(|a, b| a.time.total_cmp(&b.time));
}

/// Reads the frames of `path` for `rods` rods. Rows of one time form a frame, which holds each
/// rod of `0..rods` at most once (the others are absent from it); times must increase from
/// frame to frame. The error names the line and the column at fault (the caller adds the
/// file).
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
                if time < last.time {
                    return Err(format!(
                        "line {line}: time_s = {time} comes after {} (times must increase)",
                        last.time
                    ));
                }
            }
            frames.push(Frame::empty(time, rods));
        }
        let frame = frames.last_mut().expect("a frame was just started");
        if std::mem::replace(&mut frame.present[rod], true) {
            return Err(format!(
                "line {line}: rod {rod} appears twice at time_s = {time}"
            ));
        }
        let q = [v[3], v[4], v[5], v[6]];
        if let Some(norm) = not_a_rotation(&q) {
            return Err(format!(
                "line {line}: the quaternion (qx, qy, qz, qw) = {q:?} has length {norm}, not 1"
            ));
        }
        frame.positions[rod] = [v[0], v[1], v[2]];
        frame.quaternions[rod] = q;
        frame.speeds[rod] = (v[7] * v[7] + v[8] * v[8] + v[9] * v[9]).sqrt();
    }
    if frames.is_empty() {
        return Err("no rows after the header: nothing to replay".to_string());
    }
    Ok(frames)
}

/// The length of `q` if it is not that of a rotation (1, to 1e-6), else `None`. The page
/// renormalises, so a rounding-sized error is harmless; anything more is a wrong file (and a
/// zero quaternion is the page's mark of an absent rod).
pub(super) fn not_a_rotation(q: &[f64; 4]) -> Option<f64> {
    let norm = q.iter().map(|c| c * c).sum::<f64>().sqrt();
    ((norm - 1.0).abs() > 1e-6).then_some(norm)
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
    fn rods_that_come_and_go_are_absent_from_the_frames_without_them() {
        // rod 1 is poured in at 0.01 s; rod 0 leaves through a sink before 0.02 s
        let rows = "0,0,0.5,0,0,0,0,0,1,0,0,0,0,0,0\n\
                    0.01,0,0.6,0,0,0,0,0,1,0,0,0,0,0,0\n\
                    0.01,1,1,2,3,0,0,0,1,3,4,0,0,0,0\n\
                    0.02,1,1,2,2,0,0,0,1,0,0,0,0,0,0\n";
        let frames = read("frames-come-go", rows, 2).unwrap();
        let present: Vec<_> = frames.iter().map(|f| f.present.clone()).collect();
        assert_eq!(
            present,
            vec![vec![true, false], vec![true, true], vec![false, true]]
        );
        // an absent rod's entries are zeros, its quaternion too (never a rotation)
        assert_eq!(frames[0].quaternions[1], [0.0; 4]);
        assert_eq!(frames[2].positions[0], [0.0; 3]);
        assert_eq!(frames[1].speeds, vec![0.0, 5.0]);
    }

    #[test]
    fn samples_without_a_rod_become_frames_without_rods() {
        // the rod is poured in at 0.01 s and taken out after 0.02 s, and the run goes on
        let rows = "0.01,0,0.5,0,0,0,0,0,1,0,0,0,0,0,0\n\
                    0.02,0,0.6,0,0,0,0,0,1,0,0,0,0,0,0\n";
        let mut frames = read("frames-empty-samples", rows, 1).unwrap();
        add_empty_frames(
            &mut frames,
            &[[0.0, 0.005], [0.025, 0.025], [0.03, 0.04]],
            1,
        );
        let times: Vec<f64> = frames.iter().map(|f| f.time).collect();
        assert_eq!(times, vec![0.0, 0.005, 0.01, 0.02, 0.025, 0.03, 0.04]);
        let present: Vec<bool> = frames.iter().map(|f| f.present[0]).collect();
        assert_eq!(present, vec![false, false, true, true, false, false, false]);
        assert_eq!(frames[4].quaternions[0], [0.0; 4]);
        // a time the trajectory has keeps its frame
        add_empty_frames(&mut frames, &[[0.02, 0.02]], 1);
        assert_eq!(frames.len(), 7);
        assert!(frames[3].present[0]);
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
        let later = "1,0,0,0,0,0,0,0,1,0,0,0,0,0,0\n";
        let e = read("frames-order", &format!("{later}{ok}"), 1).unwrap_err();
        assert!(e.contains("line 3: time_s = 0 comes after 1"), "{e}");
        let e = read("frames-empty", "", 1).unwrap_err();
        assert!(e.contains("no rows"), "{e}");
        let e = read("frames-short", "0,0,1\n", 1).unwrap_err();
        assert!(e.starts_with("line 2: 3 fields, expected 15"), "{e}");
    }
}
