//! The hostile scenes of issue 12, from the command line: each ends in a clear error naming
//! its field or the rod, step and time (exit code 1, no half-written file, the last good
//! state as a checkpoint when the run had started), a warning in `summary.json`, or a finite
//! run.

use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn base() -> Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/chute_brass_a.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn folder(name: &str) -> PathBuf {
    let dir = folder_of(name);
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_file(dir.with_extension("json"));
    dir
}

/// `rapier-rods resume` of the checkpoint in `out`, quiet.
fn resume(out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rapier-rods"))
        .args([
            "resume",
            &out.join("checkpoint.json").to_string_lossy(),
            "--quiet",
        ])
        .output()
        .unwrap()
}

/// Runs `scene` (written beside `out`) with `args`; the output and the wall time.
fn run(name: &str, scene: &Value, args: &[&str]) -> (Output, PathBuf, Duration) {
    let out = folder(name);
    let file = out.with_extension("json");
    std::fs::write(&file, scene.to_string()).unwrap();
    let started = Instant::now();
    let output = Command::new(env!("CARGO_BIN_EXE_rapier-rods"))
        .arg("run")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .args(args)
        .output()
        .unwrap();
    (output, out, started.elapsed())
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Every file in the folder is whole: no temporary left, every table in whole rows.
fn assert_whole(dir: &Path) {
    if !dir.exists() {
        return;
    }
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    if dir.join("vtk").is_dir() {
        entries.extend(
            std::fs::read_dir(dir.join("vtk"))
                .unwrap()
                .map(|e| e.unwrap().path()),
        );
    }
    for p in entries {
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        assert!(!name.contains(".tmp"), "{name} left behind");
        if name.ends_with(".csv") {
            let text = std::fs::read_to_string(&p).unwrap();
            assert!(text.ends_with('\n'), "{name}");
            let width = text.lines().next().unwrap().split(',').count();
            assert!(
                text.lines().all(|l| l.split(',').count() == width),
                "{name}"
            );
        }
        if name.ends_with(".json") {
            serde_json::from_str::<Value>(&std::fs::read_to_string(&p).unwrap())
                .unwrap_or_else(|e| panic!("{name}: {e}"));
        }
    }
}

fn refused(name: &str, scene: Value, args: &[&str], needles: &[&str]) {
    let (o, out, wall) = run(name, &scene, args);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{name}: {e}");
    for n in needles {
        assert!(e.contains(n), "{name}: {n:?} not in {e}");
    }
    assert!(wall < Duration::from_secs(30), "{name} took {wall:?}");
    assert!(
        !out.join("summary.json").exists(),
        "{name}: a summary of a run that failed"
    );
    assert_whole(&out);
}

#[test]
fn scenes_that_would_never_end_are_refused_at_once() {
    let mut s = base();
    s["defaults"]["radius"] = json!(1e-320);
    refused("radius", s, &[], &["radius", "1e-320", "subnormal"]);
    let mut s = base();
    s["materials"]["brass"] =
        json!({ "density": 8500, "young_modulus": 1e308, "poisson_ratio": 0.3 });
    refused(
        "young",
        s,
        &[],
        &["time_step = auto", "would be 0 s", "Young's moduli"],
    );
    let mut s = base();
    s["impact_speed"] = json!(1e308);
    refused(
        "impact",
        s,
        &[],
        &["would be 0 s", "impact_speed, as given"],
    );
    let mut s = base();
    s["gravity"] = json!([0, 0, -1e308]);
    // free fall at 1e308 m/s² over the chute: 7.7e153 m/s, a step of ~1e-37 s
    refused(
        "gravity",
        s,
        &[],
        &["steps", "cap of 1.000e9", "--max-steps"],
    );
    let mut s = base();
    s["duration"] = json!(1e308);
    refused(
        "duration",
        s,
        &[],
        &["steps", "cap of 1.000e9", "--max-steps"],
    );
    let mut s = base();
    s["time_step"] = json!(1e-300);
    refused("time_step", s, &[], &["6.000e299 steps", "--max-steps"]);
    // the cap is the user's to set: a 0.01 s run of ~47 600 steps under a cap of 1000
    refused(
        "cap",
        base(),
        &["--duration", "0.01", "--max-steps", "1000"],
        &["cap of 1.000e3"],
    );
    let mut s = base();
    s["guards"] = json!({ "max_steps": 1000 });
    refused("scene-cap", s, &["--duration", "0.01"], &["cap of 1.000e3"]);
    let mut s = base();
    s["name"] = json!("x".repeat(10_000_000));
    refused(
        "name",
        s,
        &[],
        &["name", "10000000 characters", "at most 1000"],
    );
    let mut s = base();
    s["guards"] = json!({ "overlap_warning": 0.5, "overlap_error": 0.2 });
    refused(
        "guard-order",
        s,
        &[],
        &["guards.overlap_warning", "must not exceed"],
    );
}

#[test]
fn options_that_cannot_run_are_refused_before_any_file() {
    for (name, args, needles) in [
        (
            "steps-0",
            &["--steps", "0"][..],
            &["--steps = 0", "at least 1"][..],
        ),
        (
            // a checkpoint synced to disk at every step of 9.8e-8 s
            "checkpoint-tiny",
            &["--checkpoint-every", "1e-300"],
            &["--checkpoint-every = 1e-300", "at least the time step"],
        ),
    ] {
        refused(name, base(), args, needles);
        assert!(!folder_of(name).exists(), "{name}: a folder was made");
    }
}

/// Under rapier's own contacts the step is rapier's (1/60 s): a shorter duration runs one
/// whole step, and says so.
#[test]
fn a_duration_shorter_than_rapiers_step_is_warned() {
    let (o, out, _) = run(
        "rapier-short",
        &base(),
        &["--law", "rapier", "--duration", "0.002"],
    );
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert!(
        e.contains("duration = 0.002 is shorter than rapier's time step 1.667e-2 s"),
        "{e}"
    );
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["steps"], 1);
    // the scene's sample interval (5 ms) is shorter than rapier's step too, its contact
    // interval (10 ms) as well, and its VTK interval (50 ms) is not; the scene's own remarks,
    // made for the DEM's 0.2 µs step and the scene's 0.6 s, are gone
    let warnings: Vec<&str> = summary["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap())
        .collect();
    let about = |field: &str| warnings.iter().filter(|w| w.starts_with(field)).count();
    assert_eq!(
        about("output.sample_interval = 0.005 is shorter than rapier's"),
        1,
        "{warnings:?}"
    );
    assert_eq!(
        about("output.contact_interval = 0.01 is shorter than rapier's"),
        1,
        "{warnings:?}"
    );
    // 50 ms is three of rapier's steps, exactly
    assert_eq!(about("output.vtk_interval"), 0, "{warnings:?}");
    assert_eq!(about("duration"), 1, "{warnings:?}");
}

/// The scene's remarks on its step, made for the DEM step and its own duration, give way to the
/// run's: under rapier's step, and for a `--duration` (in the run and when it is resumed).
#[test]
fn remarks_made_for_the_scenes_step_and_duration_give_way_to_the_runs() {
    let warnings_of = |out: &Path| -> Vec<String> {
        let text = std::fs::read_to_string(out.join("summary.json")).unwrap();
        let summary: Value = serde_json::from_str(&text).unwrap();
        summary["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .map(|w| w.as_str().unwrap().to_string())
            .collect()
    };
    // a 50 ms run of scene `s` under rapier's law, in folder `name`: its warnings
    let rapier_warnings = |name: &str, s: &Value| {
        let (o, out, _) = run(name, s, &["--law", "rapier", "--duration", "0.05"]);
        assert!(o.status.success(), "{}", stderr(&o));
        warnings_of(&out)
    };
    // 10 ns: shorter than the DEM's 0.2 µs step as well as rapier's
    let mut s = base();
    s["output"]["sample_interval"] = json!(1e-8);
    let warnings = rapier_warnings("stale-rapier", &s);
    let about = |w: &[String], text: &str| w.iter().filter(|x| x.contains(text)).count();
    assert_eq!(
        about(&warnings, "sample_interval = 1e-8 is shorter than rapier's"),
        1
    );
    assert_eq!(about(&warnings, "than the time step"), 0, "{warnings:?}");
    // 25 ms is 1.5 of rapier's steps: rounded to 2, samples come every 33 ms, and it says so
    s["output"]["vtk_interval"] = json!(0.025);
    let warnings = rapier_warnings("coarse-rapier", &s);
    let expected = "output.vtk_interval = 0.025 is not near a whole number of rapier's time \
                    steps (1.667e-2 s): a sample every 2 steps, 3.333e-2 s";
    assert_eq!(about(&warnings, expected), 1, "{warnings:?}");
    // a scene of 1 ns, run for 1 ms with checkpoints: no remark on the scene's duration,
    // resumed or not
    let mut s = base();
    s["duration"] = json!(1e-9);
    let args = ["--duration", "0.001", "--checkpoint-every", "0.0005"];
    let (o, out, _) = run("stale-duration", &s, &args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(about(&warnings_of(&out), "duration = 1e-9"), 0);
    let resumed = resume(&out);
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    assert_eq!(about(&warnings_of(&out), "duration = 1e-9"), 0);
}

/// A `--duration` shorter than the DEM's step runs one step, and says so, as the scene's own
/// duration would.
#[test]
fn a_duration_option_shorter_than_the_step_is_warned() {
    let (o, out, _) = run("paper-short", &base(), &["--duration", "1e-12"]);
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert!(
        e.contains("duration = 1e-12 is shorter than the time step")
            && e.contains("the run takes one step"),
        "{e}"
    );
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["steps"], 1);
}

/// The output folder `run` gives the run `name` (without clearing it, unlike [`folder`]).
fn folder_of(name: &str) -> PathBuf {
    std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("rapier-rods-guards-{name}"))
}

#[test]
fn a_force_beyond_the_contacts_stops_at_the_first_step_with_the_last_good_state() {
    // g = 1e30 m/s²: the step is fine for the impact, but the weight pushes a rod 1.9e12 m
    // through the floor within one step
    let mut s = base();
    s["gravity"] = json!([0, 0, -1e30]);
    let (o, out, _) = run("g1e30", &s, &["--duration", "1.4e-5"]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    for n in [
        "step 1,",
        "t = ",
        "rod 0 moves",
        "in one step",
        "limit 20%",
        "checkpoint.json",
    ] {
        assert!(e.contains(n), "{n:?} not in {e}");
    }
    assert_whole(&out);
    // the checkpoint holds the state before the step: resuming it fails the same way
    let resumed = resume(&out);
    assert_eq!(resumed.status.code(), Some(1));
    assert!(stderr(&resumed).contains("step 1,"), "{}", stderr(&resumed));
}

/// The chute with one free rod sliding at `speed` (m/s) into a fixed rod 0.2 m ahead.
fn shot(speed: f64) -> Value {
    let mut s = base();
    let rods = s["rods"].as_array().unwrap().clone();
    let mut list = vec![
        json!({ "position": [0.1, -0.07, 1.98e-3], "axis": [1, 0, 0], "velocity": [speed, 0, 0] }),
    ];
    list.extend(rods[4..].iter().cloned());
    s["rods"] = json!(list);
    s["duration"] = json!(0.3 / speed + 0.002);
    s
}

#[test]
fn fast_impacts_beyond_small_strain_are_errors_and_moderate_ones_warnings() {
    // Hertz's peak overlap of a brass cap on a brass side grows as v^0.8: above 20% of r
    // from about 20 m/s (it is 8 mm, four radii, at 1000 m/s)
    for speed in [1000.0, 100.0] {
        let (o, out, _) = run(&format!("shot{speed}"), &shot(speed), &[]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{e}");
        for n in [
            "blew up at step",
            "rod 0 and rod 1 overlap",
            "% of the radius (limit 20%)",
        ] {
            assert!(e.contains(n), "{speed}: {n:?} not in {e}");
        }
        assert!(out.join("checkpoint.json").is_file());
        assert_whole(&out);
        // the rod did not pass through: it is still upstream of the fixed rod
        let table = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
        let last_x: f64 = table
            .lines()
            .rfind(|l| l.split(',').nth(1) == Some("0"))
            .unwrap()
            .split(',')
            .nth(2)
            .unwrap()
            .parse()
            .unwrap();
        assert!(last_x < 0.3, "{speed}: x = {last_x}");
        // the samples up to the error can be replayed: the shapes are written on failure
        assert!(out.join("geometry.json").is_file());
        let view = Command::new(env!("CARGO_BIN_EXE_rapier-rods"))
            .arg("view")
            .arg(&out)
            .output()
            .unwrap();
        assert!(view.status.success(), "{speed}: {}", stderr(&view));
        assert!(out.join("viewer.html").is_file());
    }
    let (o, out, _) = run("shot10", &shot(10.0), &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let fraction = summary["largest_overlap_fraction"].as_f64().unwrap();
    assert!((0.05..0.2).contains(&fraction), "{fraction}");
    let warnings = summary["guard_warnings"].as_array().unwrap();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].as_str().unwrap().contains("overlap"),
        "{warnings:?}"
    );
    assert!(stderr(&o).contains("warning: at step"), "{}", stderr(&o));
    // the thresholds are settable
    let mut s = shot(10.0);
    s["guards"] = json!({ "overlap_warning": 0.19 });
    let (o, out, _) = run("shot10-quiet", &s, &[]);
    assert_eq!(o.status.code(), Some(0));
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["guard_warnings"], json!([]));
    let mut s = shot(10.0);
    s["guards"] = json!({ "overlap_warning": 0.01, "overlap_error": 0.05 });
    let (o, _, _) = run("shot10-strict", &s, &[]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("(limit 5%)"), "{}", stderr(&o));
}

#[test]
fn an_enormous_friction_coefficient_gives_a_finite_run_that_does_not_gain_energy() {
    let mut s = base();
    s["pairs"]["brass-abs"] =
        json!({ "friction": 1e308, "restitution": 0.6, "tangential": "coulomb" });
    let (o, out, _) = run("friction", &s, &["--duration", "0.01"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let (start, end) = (
        summary["energy_start"].as_f64().unwrap(),
        summary["energy_end"].as_f64().unwrap(),
    );
    assert!(end.is_finite() && end <= start, "{start} -> {end}");
    assert_eq!(summary["guard_warnings"], json!([]));
}
