//! `rapier-rods view`: the page is self-contained and holds the trajectory's numbers, rods that
//! come and go are absent where the trajectory lacks them, bad run folders get errors naming
//! the file, and (with Chromium) the rods are drawn where the trajectory says and nowhere
//! else.

use rapier_rods::app::viewer::{self, ViewerError, ViewerOptions};
use std::path::{Path, PathBuf};
use std::process::Command;

/// A folder under the system's temporary folder, removed when dropped (also on failure).
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> TempDir {
        let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join(format!("rapier-rods-viewer-test-{name}"));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("create the test folder");
        TempDir(dir)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn cli() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rapier-rods"))
}

/// Runs the brass chute (arrangement A) for `duration` seconds into `dir/run`.
fn run_chute(dir: &Path, duration: f64) -> PathBuf {
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/chute_brass_a.json");
    run_scene(&scene, &["--duration", &duration.to_string()], dir)
}

/// Runs `scene` quietly with `args` into `dir/run`, which it returns; panics with the run's
/// errors if it fails.
fn run_scene(scene: &Path, args: &[&str], dir: &Path) -> PathBuf {
    let out = dir.join("run");
    succeed(
        cli()
            .arg("run")
            .arg(scene)
            .arg("--quiet")
            .args(args)
            .arg("--out")
            .arg(&out),
    );
    out
}

/// Runs `command`; panics with its errors if it fails.
fn succeed(command: &mut Command) {
    let status = command.output().expect("start rapier-rods");
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
}

/// Writes a scene over a brass-on-ABS floor at z = 0 into `dir/scene.json`, with `fields`
/// (its rods, pours, sinks) added to the floor, the materials and the timing (0.08 s,
/// sampled every 5 ms); its path.
fn floor_scene(dir: &Path, name: &str, fields: serde_json::Value) -> PathBuf {
    let mut scene = serde_json::json!({
        "name": name,
        "materials": { "brass": "brass", "abs": "abs" },
        "pairs": { "default": { "friction": 0.3, "restitution": 0.6, "tangential": "coulomb" } },
        "gravity": [0, 0, -9.81],
        "walls": [ { "point": [0, 0, 0], "normal": [0, 0, 1], "material": "abs" } ],
        "defaults": { "radius": 0.00198, "length": 0.11704, "material": "brass" },
        "time_step": "auto",
        "duration": 0.08,
        "output": { "sample_interval": 0.005 }
    });
    for (key, value) in fields.as_object().expect("fields are an object") {
        scene[key] = value.clone();
    }
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join("scene.json");
    std::fs::write(&path, scene.to_string()).unwrap();
    path
}

/// Runs a scene whose rods come and go into `dir/run`: rod 0 lies on the floor throughout,
/// rod 1 falls into a sink above the floor (removed near 0.055 s), and a pour adds two rods,
/// from 0.03 s.
fn run_comings_and_goings(dir: &Path) -> PathBuf {
    let fields = serde_json::json!({
        "rods": [
            { "position": [0.0, 0.0, 0.00198], "axis": [1, 0, 0] },
            { "position": [0.3, 0.0, 0.03], "axis": [0, 1, 0] }
        ],
        "pour": [ {
            "region": { "box": { "min": [-0.25, -0.05, 0.02], "max": [-0.15, 0.05, 0.03] } },
            "rods": { "radius": 0.00198, "length": 0.11704, "material": "brass" },
            "rate": 100, "start": 0.03, "end": 0.05, "seed": 3
        } ],
        "sinks": [ { "region": { "box": { "min": [0.2, -0.1, 0.0], "max": [0.4, 0.1, 0.015] } } } ]
    });
    let scene = floor_scene(dir, "rods poured in and taken out", fields);
    run_scene(&scene, &[], dir)
}

/// Runs a scene that a sink empties into `dir/run`: its one rod falls into the sink (removed
/// near 0.055 s) and the run goes on to 0.08 s without a rod.
fn run_emptied(dir: &Path) -> PathBuf {
    run_scene(&emptied_scene(dir), &[], dir)
}

/// Writes the scene of [`run_emptied`] into `dir`; its path.
fn emptied_scene(dir: &Path) -> PathBuf {
    let fields = serde_json::json!({
        // across both floor axes, so that the floor drawn around it is not a thin strip
        "rods": [ { "position": [0.3, 0.0, 0.03], "axis": [1, 1, 0] } ],
        "sinks": [ { "region": { "box": { "min": [0.2, -0.1, 0.0], "max": [0.4, 0.1, 0.015] } } } ]
    });
    floor_scene(dir, "a rod taken out, none left", fields)
}

/// The trajectory's rows: time, rod, then the 13 numbers.
fn trajectory_rows(run: &Path) -> Vec<Vec<f64>> {
    let mut reader = csv::Reader::from_path(run.join("trajectory.csv")).unwrap();
    reader
        .records()
        .map(|r| r.unwrap().iter().map(|f| f.parse().unwrap()).collect())
        .collect()
}

/// The data block of a page, parsed.
fn data_block(html: &str) -> serde_json::Value {
    let open = r#"<script type="application/json" id="rapier-rods-data">"#;
    let start = html.find(open).expect("data block") + open.len();
    let end = start
        + html[start..]
            .find("</script>")
            .expect("end of the data block");
    serde_json::from_str(&html[start..end]).expect("the data block is JSON")
}

/// Standard base64, decoded independently of the crate's encoder.
fn unbase64(text: &str) -> Vec<u8> {
    let value = |c: u8| -> u32 {
        match c {
            b'A'..=b'Z' => u32::from(c - b'A'),
            b'a'..=b'z' => u32::from(c - b'a') + 26,
            b'0'..=b'9' => u32::from(c - b'0') + 52,
            b'+' => 62,
            b'/' => 63,
            _ => panic!("not base64: {c}"),
        }
    };
    let mut out = Vec::new();
    for chunk in text.as_bytes().chunks(4) {
        let data: Vec<u8> = chunk.iter().copied().filter(|&c| c != b'=').collect();
        let n = data
            .iter()
            .enumerate()
            .fold(0u32, |n, (k, &c)| n | value(c) << (18 - 6 * k));
        out.extend_from_slice(&n.to_be_bytes()[1..data.len()]);
    }
    out
}

fn f32s(bytes: &[u8]) -> Vec<f64> {
    bytes
        .chunks(4)
        .map(|b| f64::from(f32::from_le_bytes(b.try_into().unwrap())))
        .collect()
}

#[test]
fn the_page_is_self_contained_and_holds_the_trajectory() {
    let tmp = TempDir::new("page");
    let run = run_chute(&tmp.0, 0.02);
    let out = cli().arg("view").arg(&run).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let html = std::fs::read_to_string(run.join("viewer.html")).unwrap();

    // Nothing to fetch: no linked files, exactly the two inline scripts, and the only URL is
    // the XHTML namespace three.js names when it makes elements.
    for linked in [" src=", " href=", "<link", "@import", "url("] {
        assert!(!html.contains(linked), "the page links something: {linked}");
    }
    assert_eq!(html.matches("<script").count(), 2);
    assert_eq!(html.matches("</script>").count(), 2);
    for (at, _) in html.match_indices("://") {
        let scheme = &html[..at];
        if scheme.ends_with("http") || scheme.ends_with("https") {
            assert!(
                html[at..].starts_with("://www.w3.org/"),
                "the page names a web address at byte {at}"
            );
        }
    }

    // The data decode to the trajectory's numbers.
    let data = data_block(&html);
    let rows = trajectory_rows(&run);
    let frames = &data["frames"];
    let (count, rods) = (
        frames["count"].as_u64().unwrap() as usize,
        frames["rods"].as_u64().unwrap() as usize,
    );
    assert_eq!(rods, 6);
    assert_eq!(count * rods, rows.len());
    assert_eq!(frames["kept_every"], 1);
    let origin: Vec<f64> = data["origin"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let time: Vec<f64> = unbase64(frames["time"].as_str().unwrap())
        .chunks(8)
        .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
        .collect();
    let position = f32s(&unbase64(frames["position"].as_str().unwrap()));
    let speed = f32s(&unbase64(frames["speed"].as_str().unwrap()));
    let quaternion: Vec<f64> = unbase64(frames["quaternion"].as_str().unwrap())
        .chunks(2)
        .map(|b| f64::from(i16::from_le_bytes(b.try_into().unwrap())) / 32767.0)
        .collect();
    assert_eq!(time.len(), count);
    assert_eq!(position.len(), count * rods * 3);
    assert_eq!(quaternion.len(), count * rods * 4);
    let mut max_speed = 0.0f64;
    for row in &rows {
        let frame = time
            .iter()
            .position(|&t| t == row[0])
            .expect("the row's time is a frame");
        let k = frame * rods + row[1] as usize;
        for c in 0..3 {
            let p = position[3 * k + c] + origin[c];
            assert!(
                (p - row[2 + c]).abs() < 1e-7,
                "rod {} at t = {}: {p}",
                row[1],
                row[0]
            );
        }
        for c in 0..4 {
            assert!((quaternion[4 * k + c] - row[5 + c]).abs() <= 0.5 / 32767.0 + 1e-12);
        }
        let v = (row[9] * row[9] + row[10] * row[10] + row[11] * row[11]).sqrt();
        assert!(
            (speed[k] - v).abs() <= 1e-6 * v.max(1e-3),
            "{} {v}",
            speed[k]
        );
        max_speed = max_speed.max(v);
    }
    assert!((frames["max_speed"].as_f64().unwrap() - max_speed).abs() < 1e-12);

    // Rods and walls as geometry.json has them; the chute's floor cut at its side walls.
    let geometry: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("geometry.json")).unwrap()).unwrap();
    assert_eq!(data["rods"], geometry["rods"]);
    let walls = data["walls"].as_array().unwrap();
    assert_eq!(walls.len(), 3);
    assert_eq!(walls[0]["kind"], "plane");
    for corner in walls[0]["corners"].as_array().unwrap() {
        let y = corner[1].as_f64().unwrap() + origin[1];
        let z = corner[2].as_f64().unwrap() + origin[2];
        assert!(y.abs() <= 0.15 + 1e-9 && z.abs() < 1e-9, "{corner}");
    }
    let mut names: Vec<String> = std::fs::read_dir(&run)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.retain(|n| n.contains(".tmp"));
    assert!(names.is_empty(), "temporaries left: {names:?}");
}

#[test]
fn rods_that_come_and_go_are_absent_from_the_frames_that_lack_them() {
    let tmp = TempDir::new("come-go");
    let run = run_comings_and_goings(&tmp.0);
    viewer::view(&run, &ViewerOptions::default()).unwrap();
    let data = data_block(&std::fs::read_to_string(run.join("viewer.html")).unwrap());
    let frames = &data["frames"];
    let rods = frames["rods"].as_u64().unwrap() as usize;
    assert_eq!(rods, 4, "two placed, two poured");
    let time: Vec<f64> = unbase64(frames["time"].as_str().unwrap())
        .chunks(8)
        .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
        .collect();
    let quaternion: Vec<i16> = unbase64(frames["quaternion"].as_str().unwrap())
        .chunks(2)
        .map(|b| i16::from_le_bytes(b.try_into().unwrap()))
        .collect();
    // which entries the trajectory has rows for, read from the file itself
    let mut has_row = vec![false; time.len() * rods];
    for row in trajectory_rows(&run) {
        let frame = time.iter().position(|&t| t == row[0]).unwrap();
        has_row[frame * rods + row[1] as usize] = true;
    }
    for (k, &row) in has_row.iter().enumerate() {
        let zero = quaternion[4 * k..4 * k + 4].iter().all(|&c| c == 0);
        assert_eq!(zero, !row, "frame {}, rod {}", k / rods, k % rods);
    }
    // the run did what the scene says: rod 1 leaves, rods 2 and 3 arrive
    let present = |frame: usize, rod: usize| has_row[frame * rods + rod];
    let last = time.len() - 1;
    assert!(present(0, 0) && present(0, 1) && !present(0, 2) && !present(0, 3));
    assert!(present(last, 0) && !present(last, 1) && present(last, 2) && present(last, 3));
    // the sunk rod was a free rod, as the scene says, though its body is gone at the end
    let geometry: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("geometry.json")).unwrap()).unwrap();
    let fixed: Vec<_> = geometry["rods"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["fixed"].as_bool().unwrap())
        .collect();
    assert_eq!(fixed, vec![false; 4]);
}

/// The frames' times and quaternions (`[x, y, z, w]` × 32767 per rod and frame) of `run`'s
/// page, written anew.
fn page_frames(run: &Path) -> (Vec<f64>, Vec<i16>) {
    viewer::view(run, &ViewerOptions::default()).unwrap();
    let data = data_block(&std::fs::read_to_string(run.join("viewer.html")).unwrap());
    let frames = &data["frames"];
    let time = unbase64(frames["time"].as_str().unwrap())
        .chunks(8)
        .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
        .collect();
    let quaternion = unbase64(frames["quaternion"].as_str().unwrap())
        .chunks(2)
        .map(|b| i16::from_le_bytes(b.try_into().unwrap()))
        .collect();
    (time, quaternion)
}

/// `geometry.json`'s stretches of samples without a rod, `[first, last]` (s) each.
fn empty_samples(run: &Path) -> Vec<[f64; 2]> {
    let geometry: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("geometry.json")).unwrap()).unwrap();
    serde_json::from_value(geometry["empty_samples"].clone()).unwrap_or_default()
}

/// The distinct times of `run`'s trajectory rows.
fn row_times(run: &Path) -> Vec<f64> {
    let mut times: Vec<f64> = trajectory_rows(run).iter().map(|r| r[0]).collect();
    times.dedup();
    times
}

/// A run that a sink empties has no trajectory row once its last rod is gone; `geometry.json`
/// gives the samples without a rod, and the page has frames without rods at the first and the
/// last of them: the rod leaves as any rod that a sink takes, not left standing at its last
/// place to the end.
#[test]
fn a_run_that_a_sink_empties_ends_with_frames_without_rods() {
    let tmp = TempDir::new("emptied");
    let run = run_emptied(&tmp.0);
    let times = row_times(&run);
    let last_row = *times.last().unwrap();
    assert!(
        last_row > 0.04 && last_row < 0.07,
        "the rod left at {last_row} s"
    );
    let stretches = empty_samples(&run);
    assert_eq!(stretches.len(), 1, "{stretches:?}");
    let [first, last] = stretches[0];
    // the next sample, the scene's interval of 5 ms later (whole steps), to its end at 0.08 s
    assert!(
        (first - last_row - 0.005).abs() < 1e-5,
        "emptied at {first}"
    );
    assert!((last - 0.08).abs() < 1e-5, "ended at {last}");
    let (time, quaternion) = page_frames(&run);
    assert_eq!(time.len(), times.len() + 2);
    assert_eq!(time[..times.len()], times[..]);
    assert_eq!(time[times.len()..], [first, last]);
    assert_eq!(quaternion.len(), 4 * time.len());
    let n = quaternion.len();
    assert!(quaternion[n - 8..].iter().all(|&c| c == 0));
    assert!(quaternion[n - 12..n - 8].iter().any(|&c| c != 0));
    // stopped while empty and resumed from its checkpoint, the run keeps when that began
    let split = tmp.0.join("split");
    let scene = emptied_scene(&split);
    let part = run_scene(
        &scene,
        &["--duration", "0.066", "--checkpoint-every", "0.066"],
        &split,
    );
    succeed(cli().arg("resume").arg(part.join("checkpoint.json")).args([
        "--duration",
        "0.08",
        "--quiet",
    ]));
    assert_eq!(empty_samples(&part), stretches);
    // a checkpoint whose stretches are not a list of times is refused, naming them
    let bad = tmp.0.join("bad");
    let part = run_scene(
        &emptied_scene(&bad),
        &["--duration", "0.066", "--checkpoint-every", "0.066"],
        &bad,
    );
    let checkpoint = part.join("checkpoint.json");
    let mut saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&checkpoint).unwrap()).unwrap();
    saved["recorders"]["geometry"]["empty"] = serde_json::json!("x");
    std::fs::write(&checkpoint, saved.to_string()).unwrap();
    let refused = cli()
        .arg("resume")
        .arg(&checkpoint)
        .args(["--duration", "0.08", "--quiet"])
        .output()
        .unwrap();
    let message = String::from_utf8_lossy(&refused.stderr);
    assert!(!refused.status.success(), "{message}");
    assert!(
        message.contains("geometry.json") && message.contains("\"empty\": invalid type"),
        "{message}"
    );
    // a run that keeps a rod throughout has no such field
    let kept = run_comings_and_goings(&tmp.0.join("kept"));
    let geometry = std::fs::read_to_string(kept.join("geometry.json")).unwrap();
    assert!(!geometry.contains("empty_samples"));
}

/// A scene that starts empty and fills from a pour has frames without rods before its first
/// rod, at the first and last sample without one, as the run that a sink then empties does at
/// its end.
#[test]
fn samples_before_a_pour_are_frames_without_rods() {
    let tmp = TempDir::new("pour-first");
    let fields = serde_json::json!({
        "pour": [ {
            "region": { "box": { "min": [0.25, -0.05, 0.02], "max": [0.35, 0.05, 0.03] } },
            "rods": { "radius": 0.00198, "length": 0.11704, "material": "brass" },
            "rate": 100, "start": 0.02, "end": 0.03, "seed": 5
        } ],
        "sinks": [ { "region": { "box": { "min": [0.2, -0.1, 0.0], "max": [0.4, 0.1, 0.015] } } } ]
    });
    let scene = floor_scene(&tmp.0, "poured into a sink", fields);
    let run = run_scene(&scene, &[], &tmp.0);
    let times = row_times(&run);
    let stretches = empty_samples(&run);
    assert_eq!(stretches.len(), 2, "{stretches:?}");
    // from the first sample to the last before the pour's rod
    assert_eq!(stretches[0][0], 0.0);
    assert!(
        (times[0] - stretches[0][1] - 0.005).abs() < 1e-5,
        "{stretches:?}, {times:?}"
    );
    let (time, quaternion) = page_frames(&run);
    assert_eq!(time[..2], stretches[0]);
    assert_eq!(time[2..2 + times.len()], times[..]);
    assert_eq!(time[2 + times.len()..], stretches[1]);
    assert!(quaternion[..8].iter().all(|&c| c == 0));
    assert!(quaternion[8..12].iter().any(|&c| c != 0));
}

#[test]
fn frames_above_the_limit_are_thinned_with_a_note() {
    let tmp = TempDir::new("thin");
    let run = run_chute(&tmp.0, 0.02);
    let input = viewer::ViewerInput::load(&run).unwrap();
    let total = input.frames.len();
    assert_eq!(total, 5);
    // Room for three frames of six rods: the first, the third and the last of five.
    let per_frame = 8 + 6 * viewer::data::BYTES_PER_ROD_FRAME;
    let page = run.join("small.html");
    let report = viewer::write_viewer(
        &input,
        &page,
        &ViewerOptions {
            max_data_bytes: 3 * per_frame,
        },
    )
    .unwrap();
    assert_eq!((report.frames_kept, report.kept_every), (3, 2));
    let note = report.note.unwrap();
    assert!(note.contains("kept every 2nd frame and the last"), "{note}");
    let data = data_block(&std::fs::read_to_string(&page).unwrap());
    let time: Vec<f64> = unbase64(data["frames"]["time"].as_str().unwrap())
        .chunks(8)
        .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
        .collect();
    let all: Vec<f64> = input.frames.iter().map(|f| f.time).collect();
    assert_eq!(time, [all[0], all[2], all[4]]);

    let err = viewer::write_viewer(
        &input,
        &page,
        &ViewerOptions {
            max_data_bytes: per_frame,
        },
    )
    .unwrap_err();
    assert!(
        matches!(err, ViewerError::TooLarge { rods: 6, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("--max-mib"), "{err}");

    // An input built by hand gets the loader's checks.
    let mut bad = input.clone();
    bad.frames[1].positions[2][0] = f64::NAN;
    let err = viewer::write_viewer(&bad, &page, &ViewerOptions::default()).unwrap_err();
    assert!(err.to_string().starts_with("frame 1 (t = "), "{err}");
    let mut bad = input.clone();
    bad.frames[3].speeds.pop();
    let err = viewer::write_viewer(&bad, &page, &ViewerOptions::default()).unwrap_err();
    assert!(
        err.to_string().contains("does not hold the 6 rods"),
        "{err}"
    );
    // a present rod must turn by a rotation: a quaternion of 1e-5 would round to the page's
    // mark of absence
    let mut bad = input.clone();
    bad.frames[2].quaternions[4] = [1e-5, 0.0, 0.0, 0.0];
    let err = viewer::write_viewer(&bad, &page, &ViewerOptions::default()).unwrap_err();
    assert!(
        err.to_string().contains("rod 4's quaternion") && err.to_string().contains("not 1"),
        "{err}"
    );
}

#[test]
fn bad_folders_name_the_missing_or_malformed_file() {
    let tmp = TempDir::new("bad");
    let run = run_chute(&tmp.0, 0.01);
    let view_err = |dir: &Path| -> String {
        let e = viewer::view(dir, &ViewerOptions::default()).unwrap_err();
        assert!(
            !dir.join("viewer.html").exists(),
            "a page was written for {dir:?}"
        );
        e.to_string()
    };
    let copy = |name: &str, skip: &str| -> PathBuf {
        let d = tmp.0.join(name);
        std::fs::create_dir_all(&d).unwrap();
        for f in ["geometry.json", "trajectory.csv", "summary.json"] {
            if f != skip {
                std::fs::copy(run.join(f), d.join(f)).unwrap();
            }
        }
        d
    };

    let nowhere = tmp.0.join("no-such-run");
    let e = view_err(&nowhere);
    assert!(
        e.contains("no-such-run") && e.contains("no such folder"),
        "{e}"
    );
    let a_file = tmp.0.join("a-file.txt");
    std::fs::write(&a_file, "notes").unwrap();
    let e = view_err(&a_file);
    assert!(
        e.contains("a-file.txt: not a folder (give the output folder"),
        "{e}"
    );

    let d = copy("no-geometry", "geometry.json");
    let e = view_err(&d);
    assert!(e.contains("no-geometry/geometry.json is missing"), "{e}");

    let d = copy("no-trajectory", "trajectory.csv");
    let e = view_err(&d);
    assert!(e.contains("no-trajectory/trajectory.csv is missing"), "{e}");

    let d = copy("cut-geometry", "");
    let text = std::fs::read_to_string(d.join("geometry.json")).unwrap();
    std::fs::write(d.join("geometry.json"), &text[..text.len() / 2]).unwrap();
    let e = view_err(&d);
    assert!(
        e.contains("cut-geometry/geometry.json: EOF") && e.contains("line"),
        "{e}"
    );

    let d = copy("bad-radius", "");
    let text = std::fs::read_to_string(d.join("geometry.json")).unwrap();
    std::fs::write(
        d.join("geometry.json"),
        text.replacen("\"radius\": 0.00198", "\"radius\": -1", 1),
    )
    .unwrap();
    let e = view_err(&d);
    assert!(e.contains("geometry.json: rods[0].radius = -1"), "{e}");

    let d = copy("bad-row", "");
    let text = std::fs::read_to_string(d.join("trajectory.csv")).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    lines[3] = lines[3].replacen(',', ",x", 2);
    std::fs::write(d.join("trajectory.csv"), lines.join("\n")).unwrap();
    let e = view_err(&d);
    assert!(e.contains("bad-row/trajectory.csv: line 4"), "{e}");

    let d = copy("extra-rod", "");
    let mut text = std::fs::read_to_string(d.join("trajectory.csv")).unwrap();
    text.push_str("1,6,0,0,0,0,0,0,1,0,0,0,0,0,0\n");
    std::fs::write(d.join("trajectory.csv"), text).unwrap();
    let e = view_err(&d);
    assert!(e.contains("rod = 6, but geometry.json has 6 rods"), "{e}");

    let d = copy("bad-summary", "");
    std::fs::write(d.join("summary.json"), "{ not json").unwrap();
    let e = view_err(&d);
    assert!(
        e.contains("bad-summary/summary.json: key must be a string"),
        "{e}"
    );

    // The command line prints the same and fails.
    let out = cli()
        .arg("view")
        .arg(tmp.0.join("no-geometry"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("error: ") && stderr.contains("geometry.json is missing"),
        "{stderr}"
    );
    let out = cli()
        .args(["view", "--max-mib", "0"])
        .arg(&run)
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--max-mib"));
}

/// Why the browser check cannot run here, if it cannot.
fn browser_missing(check: &Path) -> Option<String> {
    let chromium = std::env::var_os("CHROMIUM")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/usr/bin/chromium"));
    if !chromium.is_file() {
        return Some(format!(
            "no Chromium at {} (apt-get install chromium, or set CHROMIUM)",
            chromium.display()
        ));
    }
    if Command::new("node").arg("--version").output().is_err() {
        return Some("no node on PATH".to_string());
    }
    let playwright = check.join("node_modules/playwright-core");
    if !playwright.is_dir() {
        return Some(format!(
            "no {} (npm ci --prefix {})",
            playwright.display(),
            check.display()
        ));
    }
    None
}

#[test]
fn chromium_draws_the_rods_where_the_trajectory_says() {
    let check = Path::new(env!("CARGO_MANIFEST_DIR")).join("viewer");
    if let Some(reason) = browser_missing(&check) {
        if std::env::var_os("RAPIER_RODS_REQUIRE_BROWSER").is_some() {
            panic!(
                "RAPIER_RODS_REQUIRE_BROWSER is set, but the browser check cannot run: {reason}"
            );
        }
        eprintln!("skipped the browser check of the viewer: {reason}");
        return;
    }
    let tmp = TempDir::new("browser");
    // Long enough for the sliders to move off their starting places by more than a diameter.
    let run = run_chute(&tmp.0, 0.1);
    check_in_browser(&check, &run);
    // and a run whose rods come (a pour) and go (a sink): hidden where they are absent
    let run = run_comings_and_goings(&tmp.0.join("come-go"));
    check_in_browser(&check, &run);
    // and one that a sink empties: at its end no rod is drawn
    let run = run_emptied(&tmp.0.join("emptied"));
    check_in_browser(&check, &run);
}

/// Writes the page of `run` and has `check_viewer.mjs` look at it in Chromium.
fn check_in_browser(check: &Path, run: &Path) {
    viewer::view(run, &ViewerOptions::default()).unwrap();
    let out = Command::new("node")
        .arg(check.join("check_viewer.mjs"))
        .arg(run)
        .current_dir(check)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}");
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
