//! Checkpoints, restart and clean interrupts, from the command line: a run of 2T and a run
//! of T resumed for T write the same bytes (the chute, and a bulk scene that pours, drains
//! and moves a wall); SIGINT and SIGTERM midway stop at a step boundary with a checkpoint
//! that resumes to the unbroken run's files, `summary.json` marked interrupted and exit code
//! 130 / 143; a folder holding a run is refused without `--force`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn exe() -> &'static str {
    env!("CARGO_BIN_EXE_rapier-rods")
}

fn path_of(relative: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(relative)
        .to_string_lossy()
        .into_owned()
}

fn fresh(name: &str) -> PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("rapier-rods-restart-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn cli(args: &[&str]) -> Output {
    Command::new(exe())
        .args(args)
        .output()
        .expect("the binary runs")
}

fn ok(args: &[&str]) -> Output {
    let out = cli(args);
    assert!(
        out.status.success(),
        "{args:?}: {}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn s(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

/// Every file of `names` (and every VTK frame and collection) is the same in both folders.
fn assert_same(a: &Path, b: &Path, names: &[&str]) {
    for name in names {
        let (x, y) = (std::fs::read(a.join(name)), std::fs::read(b.join(name)));
        let (x, y) = (x.unwrap_or_else(|e| panic!("{name}: {e}")), y.unwrap());
        assert!(
            x == y,
            "{name} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
    let list = |d: &Path| {
        let mut v: Vec<String> = std::fs::read_dir(d.join("vtk"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    let frames = list(a);
    assert_eq!(frames, list(b), "the vtk folders list other files");
    for f in &frames {
        let name = format!("vtk/{f}");
        assert!(
            std::fs::read(a.join(&name)).unwrap() == std::fs::read(b.join(&name)).unwrap(),
            "{name} differs"
        );
    }
}

fn rows(path: &Path) -> usize {
    std::fs::read_to_string(path).unwrap().lines().count() - 1
}

#[test]
fn a_run_of_t_resumed_for_t_writes_the_bytes_of_a_run_of_2t() {
    let cases = [
        ("scenes/chute_brass_a.json", "0.01", "0.02", vec![]),
        (
            "tests/scenes/pour_sink.json",
            "0.015",
            "0.03",
            vec!["sink_drain.csv", "measure_core.csv", "bulk_summary.json"],
        ),
    ];
    for (k, (scene, t, two_t, bulk)) in cases.iter().enumerate() {
        let scene = path_of(scene);
        let (whole, split) = (fresh(&format!("whole{k}")), fresh(&format!("split{k}")));
        ok(&[
            "run",
            &scene,
            "--duration",
            two_t,
            "--out",
            &s(&whole),
            "--quiet",
        ]);
        ok(&[
            "run",
            &scene,
            "--duration",
            t,
            "--checkpoint-every",
            t,
            "--out",
            &s(&split),
            "--quiet",
        ]);
        let checkpoint = split.join("checkpoint.json");
        let first_part = rows(&split.join("trajectory.csv"));
        // the wall time the checkpoint carries into the resumed run covers the first part's
        // stepping (it is written after the stepping ends)
        let wall = |file: &Path| -> f64 {
            let text = std::fs::read_to_string(file).unwrap();
            let v: serde_json::Value = serde_json::from_str(&text).unwrap();
            v["wall_time_s"].as_f64().unwrap()
        };
        let (saved, first_wall) = (wall(&checkpoint), wall(&split.join("summary.json")));
        assert!(
            saved >= first_wall && first_wall > 0.0,
            "checkpoint wall time {saved} s, first part {first_wall} s"
        );
        if !bulk.is_empty() {
            // (by the way) the bulk tables' columns carry their units, as docs/outputs.md says
            let header = |file: &str| {
                let text = std::fs::read_to_string(whole.join(file)).unwrap();
                text.lines().next().map(str::to_string)
            };
            assert_eq!(
                header("sink_drain.csv").as_deref(),
                Some("time_s,count,mass_kg,mass_rate_kg_s")
            );
            assert!(header("measure_core.csv").is_some_and(|h| h.starts_with("time_s,rods,")));
        }
        ok(&["resume", &s(&checkpoint), "--duration", two_t, "--quiet"]);
        assert!(rows(&split.join("trajectory.csv")) > first_part);
        // (by the way) the energy growth is a fraction of the scene's starting energy: none
        // for the pour, which starts empty (it used to print 2.7e304)
        let text = std::fs::read_to_string(whole.join("summary.json")).unwrap();
        let growth =
            serde_json::from_str::<serde_json::Value>(&text).unwrap()["energy_growth"].clone();
        if bulk.is_empty() {
            assert!(
                growth.as_f64().is_some_and(|g| (0.0..0.05).contains(&g)),
                "{growth}"
            );
        } else {
            assert!(growth.is_null(), "{growth}");
        }
        let total_wall = wall(&split.join("summary.json"));
        assert!(
            total_wall > saved,
            "resumed run's wall time {total_wall} s, its first part's {saved} s"
        );
        let mut names = vec![
            "trajectory.csv",
            "contacts.csv",
            "energy.csv",
            "impacts.csv",
            // with the stretches of samples without a rod, kept across the checkpoint
            "geometry.json",
        ];
        names.extend(bulk.iter().copied());
        assert_same(&whole, &split, &names);
        if !bulk.is_empty() {
            // the scene did pour, drain and touch: the identity is not of empty tables
            let summary = std::fs::read_to_string(whole.join("bulk_summary.json")).unwrap();
            let v: serde_json::Value = serde_json::from_str(&summary).unwrap();
            assert!(v["pours"][0]["poured"].as_u64().unwrap() > 40, "{summary}");
            assert!(v["sinks"][0]["removed"].as_u64().unwrap() > 0, "{summary}");
            assert!(rows(&whole.join("contacts.csv")) > 50);
        }
    }
}

/// Starts a run in the background, sends `signal` once it has written a checkpoint, waits.
fn interrupted(scene: &str, dir: &Path, signal: &str) -> Output {
    let child = Command::new(exe())
        .args([
            "run",
            scene,
            "--duration",
            "0.2",
            "--checkpoint-every",
            "0.005",
            "--out",
            &s(dir),
            "--quiet",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while !dir.join("checkpoint.json").exists() {
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "no checkpoint came"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let kill = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    child.wait_with_output().unwrap()
}

#[test]
fn sigint_midway_leaves_a_checkpoint_that_resumes_to_the_unbroken_run() {
    let scene = path_of("scenes/chute_brass_a.json");
    let (whole, cut) = (fresh("sigint-whole"), fresh("sigint-cut"));
    let out = interrupted(&scene, &cut, "INT");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(130),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("interrupted by SIGINT"), "{stdout}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(cut.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "interrupted");
    assert_eq!(summary["signal"], "SIGINT");
    let stopped_at = summary["duration"].as_f64().unwrap();
    assert!(stopped_at > 0.0 && stopped_at < 0.2, "{stopped_at}");
    // every table is whole rows, up to the stop
    for table in ["trajectory.csv", "contacts.csv", "energy.csv"] {
        let text = std::fs::read_to_string(cut.join(table)).unwrap();
        assert!(text.ends_with('\n'));
        let width = text.lines().next().unwrap().split(',').count();
        assert!(
            text.lines().all(|l| l.split(',').count() == width),
            "{table}"
        );
    }
    ok(&["resume", &s(&cut.join("checkpoint.json")), "--quiet"]);
    ok(&[
        "run",
        &scene,
        "--duration",
        "0.2",
        "--out",
        &s(&whole),
        "--quiet",
    ]);
    assert_same(
        &whole,
        &cut,
        &[
            "trajectory.csv",
            "contacts.csv",
            "energy.csv",
            "impacts.csv",
        ],
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(cut.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "finished");
}

#[test]
fn sigterm_stops_with_143_and_an_interrupted_summary() {
    let dir = fresh("sigterm");
    let out = interrupted(&path_of("scenes/chute_brass_a.json"), &dir, "TERM");
    assert_eq!(out.status.code(), Some(143));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "interrupted");
    assert_eq!(summary["signal"], "SIGTERM");
    assert!(dir.join("checkpoint.json").is_file());
    let leftovers: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .chain(std::fs::read_dir(dir.join("vtk")).unwrap())
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

/// A run stopped before its second sample has one energy row and nothing to plot: it still
/// stops cleanly (143, an interrupted summary that names the plot it left out), and the run
/// resumed from it draws the plot.
#[test]
fn an_interrupt_before_the_second_sample_stops_cleanly_too() {
    let (dir, scene_dir) = (fresh("one-sample"), fresh("one-sample-scene"));
    std::fs::create_dir_all(&scene_dir).unwrap();
    let text = std::fs::read_to_string(path_of("scenes/chute_brass_a.json")).unwrap();
    let mut scene: serde_json::Value = serde_json::from_str(&text).unwrap();
    scene["output"]["sample_interval"] = serde_json::json!(0.2);
    let scene_path = scene_dir.join("one_sample.json");
    std::fs::write(&scene_path, scene.to_string()).unwrap();
    let out = interrupted(&s(&scene_path), &dir, "TERM");
    assert_eq!(
        out.status.code(),
        Some(143),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "interrupted");
    let warnings = summary["warnings"].as_array().unwrap();
    assert!(
        warnings
            .iter()
            .any(|w| w.as_str().unwrap().starts_with("energy.png not drawn")),
        "{warnings:?}"
    );
    assert!(!dir.join("energy.png").exists());
    ok(&["resume", &s(&dir.join("checkpoint.json")), "--quiet"]);
    assert!(dir.join("energy.png").is_file());
}

#[test]
fn a_folder_holding_a_run_is_refused_unless_forced() {
    let scene = path_of("scenes/chute_brass_a.json");
    let dir = fresh("force");
    ok(&[
        "run",
        &scene,
        "--duration",
        "0.002",
        "--checkpoint-every",
        "0.001",
        "--out",
        &s(&dir),
        "--quiet",
    ]);
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    // the earlier run's replay: kept beside the next run, it would replay the old one
    ok(&["view", &s(&dir)]);
    assert!(dir.join("viewer.html").is_file());
    let again = cli(&[
        "run",
        &scene,
        "--duration",
        "0.001",
        "--out",
        &s(&dir),
        "--quiet",
    ]);
    assert_eq!(again.status.code(), Some(1));
    let e = String::from_utf8_lossy(&again.stderr);
    assert!(
        e.contains("earlier run's files") && e.contains("--force"),
        "{e}"
    );
    ok(&[
        "run",
        &scene,
        "--duration",
        "0.0004",
        "--out",
        &s(&dir),
        "--quiet",
        "--force",
    ]);
    // the earlier run's files are gone (its checkpoint, its rows, its replay), the user's
    // file stays
    assert!(!dir.join("checkpoint.json").exists());
    assert!(!dir.join("viewer.html").exists());
    let table = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let last: f64 = table
        .lines()
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((last - 0.0004).abs() < 1e-6, "{last}");
    let pvd = std::fs::read_to_string(dir.join("vtk/rods.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 2, "{pvd}");
    assert_eq!(
        std::fs::read_to_string(dir.join("notes.txt")).unwrap(),
        "mine"
    );
}

#[test]
fn unusable_folders_and_checkpoints_fail_before_the_first_step() {
    let scene = path_of("scenes/chute_brass_a.json");
    let file = fresh("a-file");
    std::fs::write(&file, "x").unwrap();
    for out in [s(&file), "/proc/rapier-rods-cannot".to_string()] {
        let started = Instant::now();
        let r = cli(&["run", &scene, "--out", &out, "--quiet"]);
        assert_eq!(r.status.code(), Some(1));
        let e = String::from_utf8_lossy(&r.stderr);
        assert!(e.contains("--out") && e.contains(&out), "{e}");
        // the scene's 1 s would take minutes: refused at once
        assert!(started.elapsed() < Duration::from_secs(20));
    }
    let r = cli(&["resume", &s(&file)]);
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("not a checkpoint"));
    let dir = fresh("old-version");
    ok(&[
        "run",
        &scene,
        "--duration",
        "0.001",
        "--checkpoint-every",
        "0.001",
        "--out",
        &s(&dir),
        "--quiet",
    ]);
    let path = dir.join("checkpoint.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    // version 1, the layout before `--steps` was kept: a run without it still resumes
    assert_eq!(v["version"], 2);
    assert!(v["run"].get("steps").is_none(), "{}", v["run"]);
    v["version"] = serde_json::json!(1);
    std::fs::write(&path, v.to_string()).unwrap();
    ok(&["resume", &s(&path), "--duration", "0.0012", "--quiet"]);
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    v["version"] = serde_json::json!(99);
    std::fs::write(&path, v.to_string()).unwrap();
    let r = cli(&["resume", &s(&path)]);
    let e = String::from_utf8_lossy(&r.stderr);
    assert!(
        e.contains("checkpoint version 99") && e.contains("reads versions 1 to 2"),
        "{e}"
    );
    let r = cli(&[
        "run",
        &scene,
        "--law",
        "rapier",
        "--checkpoint-every",
        "0.1",
        "--out",
        &s(&fresh("rapier-cp")),
    ]);
    assert!(String::from_utf8_lossy(&r.stderr).contains("--checkpoint-every"));
}

/// A `--steps` run ends at its step as if its duration were reached: resumed from a checkpoint
/// taken midway it ends there too, with the unbroken run's table, and only a `--duration`
/// takes it further.
#[test]
fn a_run_stopped_by_steps_resumes_to_the_same_end() {
    let scene = path_of("scenes/chute_brass_a.json");
    let (whole, cut) = (fresh("steps-whole"), fresh("steps-cut"));
    let run = |dir: &Path, end: &[&str]| {
        let out = s(dir);
        let mut args = vec!["run", &scene, "--out", &out, "--quiet"];
        args.extend_from_slice(end);
        args.extend_from_slice(&["--checkpoint-every", "0.0005"]);
        ok(&args);
    };
    run(&whole, &["--steps", "5000"]);
    let summary = |dir: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
    };
    assert_eq!(summary(&whole)["steps"], 5000);
    let end = summary(&whole)["duration"].as_f64().unwrap();
    // the scene's step is about 0.2 µs: 5000 steps end near 1 ms, after the checkpoint at
    // 0.5 ms
    assert!(end > 5e-4 && end < 2e-3, "{end}");
    // the checkpoint the --steps run takes at 0.5 ms (the file is overwritten at its end):
    // the same run stopped there, with the --steps run's options
    run(&cut, &["--duration", "0.0005"]);
    let path = cut.join("checkpoint.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let finished: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(whole.join("checkpoint.json")).unwrap())
            .unwrap();
    assert_eq!(finished["run"]["steps"], 5000);
    v["run"] = finished["run"].clone();
    std::fs::write(&path, v.to_string()).unwrap();
    ok(&["resume", &s(&path), "--quiet"]);
    assert_eq!(summary(&cut)["steps"], 5000);
    assert_eq!(summary(&cut)["duration"].as_f64().unwrap(), end);
    assert_same(&whole, &cut, &["trajectory.csv", "contacts.csv"]);
    // a --duration takes it further
    ok(&[
        "resume",
        &s(&cut.join("checkpoint.json")),
        "--duration",
        "0.002",
        "--quiet",
    ]);
    let longer = summary(&cut)["duration"].as_f64().unwrap();
    assert!((longer - 0.002).abs() < 1e-6, "{longer}");
}
