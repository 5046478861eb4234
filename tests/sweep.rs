//! `rapier-rods sweep` end to end: a sweep of six short variants gives the same manifest,
//! byte for byte, run locally and through a HyperQueue cluster; a sweep killed after its first
//! variant resumes with only the unfinished ones; a crashing variant is recorded and the others
//! run; bad sweep files are refused, naming the field and value, before anything is made or run.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn exe() -> &'static str {
    env!("CARGO_BIN_EXE_rapier-rods")
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh folder for one test.
fn scratch(name: &str) -> PathBuf {
    let dir =
        std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("rapier-rods-sweep-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Six variants of the calibration check's scene (a soft rod sliding into a fixed rod), each
/// 0.2 s long (the rod starts at 0.3 m/s and strikes the fixed rod at about 0.15 s): friction of every pair at two values, crossed with three restitutions from a
/// Latin hypercube; metrics from the summary and the trajectory.
fn six_variants(dir: &Path) -> PathBuf {
    let base = root().join("sweeps/calibration/slide_bounce.json");
    let sweep = serde_json::json!({
        "base": base,
        "set": [
            { "pointer": "/duration", "value": 0.2 },
            { "pointer": "/rods/0/velocity", "value": [0.3, 0, 0] }
        ],
        "factors": [
            { "name": "mu", "pointer": "/pairs/*/friction", "values": [0.2, 0.3] },
            { "name": "e", "pointer": ["/pairs/soft-soft/restitution", "/pairs/default/restitution"], "range": [0.3, 0.9] }
        ],
        "design": { "lhs": { "points": 3, "seed": 11 } },
        "metrics": [
            { "name": "steps", "summary": "/steps" },
            { "name": "x0", "rod": 0, "column": "x_m", "at": [0.1, 0.2] },
            { "name": "t_x0_60mm", "rod": 0, "column": "x_m", "first_passes": 0.06 }
        ]
    });
    let path = dir.join("six.json");
    std::fs::write(&path, serde_json::to_string_pretty(&sweep).unwrap()).unwrap();
    path
}

fn run(args: &[&str]) -> Output {
    Command::new(exe()).args(args).output().unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The manifest's rows as maps from column to cell.
fn rows(manifest: &Path) -> Vec<std::collections::BTreeMap<String, String>> {
    let mut r = csv::Reader::from_path(manifest).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    r.records()
        .map(|rec| {
            header
                .iter()
                .cloned()
                .zip(rec.unwrap().iter().map(String::from))
                .collect()
        })
        .collect()
}

fn local_sweep(sweep: &Path, out: &Path) -> Vec<u8> {
    let o = run(&[
        "sweep",
        sweep.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        "2",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    std::fs::read(out.join("manifest.csv")).unwrap()
}

#[test]
fn local_and_hyperqueue_sweeps_give_the_same_manifest() {
    let dir = scratch("hq");
    let sweep = six_variants(&dir);
    let local = local_sweep(&sweep, &dir.join("local"));
    let table = rows(&dir.join("local/manifest.csv"));
    assert_eq!(table.len(), 6);
    for row in &table {
        assert_eq!(row["status"], "done", "{row:?}");
        for column in ["steps", "x0@0.1", "x0@0.2", "t_x0_60mm"] {
            assert!(row[column].parse::<f64>().is_ok(), "{column} in {row:?}");
        }
    }
    // The grid crosses the sample: both frictions at each of the three restitutions.
    let e: std::collections::BTreeSet<&str> = table.iter().map(|r| r["e"].as_str()).collect();
    assert_eq!(e.len(), 3);
    // Higher friction, slower slide.
    let x = |k: usize| table[k]["x0@0.1"].parse::<f64>().unwrap();
    assert!(x(0) > x(3), "{} vs {}", x(0), x(3));

    let has_hq = Command::new("python3")
        .args(["-c", "import hyperqueue"])
        .status()
        .is_ok_and(|s| s.success());
    if !has_hq {
        if std::env::var("RAPIER_RODS_SKIP_HQ").as_deref() == Ok("1") {
            eprintln!("HyperQueue half skipped: RAPIER_RODS_SKIP_HQ=1 and no hyperqueue package");
            return;
        }
        panic!(
            "the Python package hyperqueue is missing (python3 -m pip install hyperqueue==0.27.0), \
             or set RAPIER_RODS_SKIP_HQ=1 to skip the HyperQueue half of this test"
        );
    }
    let started = Instant::now();
    let o = Command::new("python3")
        .arg(root().join("tools/hq_sweep.py"))
        .args([
            sweep.to_str().unwrap(),
            "--out",
            dir.join("hq").to_str().unwrap(),
            "--bin",
            exe(),
        ])
        .args(["--local-cluster", "--cores", "2"])
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{}\n{}",
        text(&o.stdout),
        text(&o.stderr)
    );
    let hq = std::fs::read(dir.join("hq/manifest.csv")).unwrap();
    assert_eq!(text(&local), text(&hq), "manifests differ");
    let timings: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("hq/hq_timings.json")).unwrap()).unwrap();
    assert_eq!(timings["tasks"], 6);
    assert_eq!(timings["failed_tasks"], 0);
    eprintln!(
        "6 variants: local and HyperQueue manifests identical ({} bytes); HyperQueue {:.1} s in all",
        hq.len(),
        started.elapsed().as_secs_f64()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

fn done_markers(out: &Path) -> Vec<(String, String)> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir(out.join("variants")).unwrap() {
        let path = entry.unwrap().path();
        if let Ok(marker) = std::fs::read_to_string(path.join("status.json")) {
            let id = path.file_name().unwrap().to_string_lossy().into_owned();
            assert!(marker.contains("\"done\""), "{id}: {marker}");
            found.push((id, marker));
        }
    }
    found.sort();
    found
}

#[cfg(unix)]
#[test]
fn a_killed_sweep_resumes_with_only_the_unfinished_variants() {
    use std::os::unix::process::CommandExt;
    let dir = scratch("kill");
    let sweep = six_variants(&dir);
    let out = dir.join("out");
    // Its own process group, killed whole as Ctrl-C or a batch system would: the sweep and the
    // run it has started.
    let mut child = Command::new(exe())
        .args([
            "sweep",
            sweep.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--jobs",
            "1",
        ])
        .process_group(0)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(120);
    while !out.join("variants").exists() || done_markers(&out).is_empty() {
        assert!(
            Instant::now() < deadline,
            "no variant finished within 120 s"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the sweep ended before it was killed"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let group = format!("-{}", child.id());
    let killed = Command::new("kill")
        .args(["-KILL", "--", &group])
        .status()
        .unwrap();
    assert!(killed.success());
    child.wait().unwrap();
    let before = done_markers(&out);
    assert!(
        !before.is_empty() && before.len() < 6,
        "{} finished before the kill",
        before.len()
    );
    assert!(
        !out.join("manifest.csv").exists(),
        "the manifest is written at the end only"
    );

    let o = run(&[
        "sweep",
        sweep.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        "2",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    let expected = format!("{} of 6 variants to run", 6 - before.len());
    assert!(err.contains(&expected), "expected '{expected}' in:\n{err}");
    assert_eq!(err.matches(" done in ").count(), 6 - before.len(), "{err}");
    let after = done_markers(&out);
    assert_eq!(after.len(), 6);
    // The variants finished before the kill were not run again: their markers are untouched.
    for (id, marker) in &before {
        let now = &after.iter().find(|(i, _)| i == id).unwrap().1;
        assert_eq!(marker, now, "{id} was run again");
    }
    let table = rows(&out.join("manifest.csv"));
    assert!(table.iter().all(|r| r["status"] == "done"));
    // A third run has nothing to do.
    let o = run(&[
        "sweep",
        sweep.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert!(
        text(&o.stdout).contains("0 run now, 6 finished earlier"),
        "{}",
        text(&o.stdout)
    );
    eprintln!(
        "killed after {} of 6; the rerun ran the other {}",
        before.len(),
        6 - before.len()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs a bad sweep file: the command fails, the message names `needles`, nothing is made.
fn refused(dir: &Path, name: &str, sweep: serde_json::Value, needles: &[&str]) {
    let path = dir.join(format!("{name}.json"));
    std::fs::write(&path, serde_json::to_string_pretty(&sweep).unwrap()).unwrap();
    let out = dir.join(format!("{name}_out"));
    let o = run(&[
        "sweep",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = text(&o.stderr);
    assert!(!o.status.success(), "{name}: accepted");
    for n in needles {
        assert!(err.contains(n), "{name}: '{n}' not in: {err}");
    }
    assert!(!out.exists(), "{name}: {} was made", out.display());
}

#[test]
fn bad_sweep_files_name_the_field_and_run_nothing() {
    let dir = scratch("bad");
    let base = root().join("sweeps/calibration/slide_bounce.json");
    let with = |factors: serde_json::Value, design: serde_json::Value| serde_json::json!({ "base": base, "factors": factors, "design": design });
    refused(
        &dir,
        "pointer",
        with(
            serde_json::json!([{ "pointer": "/pairs/brass-abs/friction", "values": [0.2] }]),
            "grid".into(),
        ),
        &[
            "factors[0].pointer",
            "/pairs/brass-abs/friction",
            "no member \"brass-abs\"",
        ],
    );
    refused(
        &dir,
        "index",
        with(
            serde_json::json!([{ "pointer": "/rods/7/velocity", "values": [[0, 0, 0]] }]),
            "grid".into(),
        ),
        &["factors[0].pointer", "/rods has 2 element(s), no index 7"],
    );
    refused(
        &dir,
        "type",
        with(
            serde_json::json!([{ "name": "mu", "pointer": "/pairs/soft-board/friction", "values": [0.2, "high"] }]),
            "grid".into(),
        ),
        &[
            "factors[0].values[1]",
            "\"high\"",
            "pairs.soft-board.friction",
            "invalid type",
        ],
    );
    refused(
        &dir,
        "range_value",
        with(
            serde_json::json!([{ "name": "e", "pointer": "/pairs/soft-soft/restitution", "range": [0.5, 1.5] }]),
            serde_json::json!({ "lhs": { "points": 4 } }),
        ),
        &["restitution", "variant v000"],
    );
    refused(
        &dir,
        "empty",
        with(
            serde_json::json!([{ "pointer": "/duration", "values": [] }]),
            "grid".into(),
        ),
        &["factors[0].values", "= []"],
    );
    refused(
        &dir,
        "negative",
        with(
            serde_json::json!([{ "pointer": "/duration", "range": [0.1, 0.2] }]),
            serde_json::json!({ "lhs": { "points": -3 } }),
        ),
        &["design.lhs.points", "-3"],
    );
    refused(
        &dir,
        "range_unsampled",
        with(
            serde_json::json!([{ "pointer": "/duration", "range": [0.1, 0.2] }]),
            "grid".into(),
        ),
        &["factors[0].range", "sampled"],
    );
    refused(
        &dir,
        "unknown_field",
        serde_json::json!({ "base": base, "factors": [{ "pointer": "/duration", "valeus": [0.1] }] }),
        &["factors[0]", "unknown field `valeus`"],
    );
    refused(
        &dir,
        "metric_rod",
        serde_json::json!({ "base": base, "metrics": [{ "name": "x9", "rod": 9, "column": "x_m", "at": 0.1 }] }),
        &["metrics[0].rod = 9", "2 rods"],
    );
    refused(
        &dir,
        "missing_base",
        serde_json::json!({ "base": "no/such/scene.json" }),
        &["base", "no/such/scene.json"],
    );
    // --collect needs a sweep folder; it does not make one.
    let plain = dir.join("plain.json");
    std::fs::write(&plain, serde_json::json!({ "base": base }).to_string()).unwrap();
    let nowhere = dir.join("nowhere");
    let o = run(&[
        "sweep",
        plain.to_str().unwrap(),
        "--out",
        nowhere.to_str().unwrap(),
        "--collect",
    ]);
    assert!(
        !o.status.success() && text(&o.stderr).contains("holds no sweep"),
        "{}",
        text(&o.stderr)
    );
    assert!(!nowhere.exists());
    let o = run(&["variant", dir.join("no-such-variant").to_str().unwrap()]);
    assert!(!o.status.success());
    let err = text(&o.stderr);
    assert!(
        err.contains("no-such-variant") && err.contains("variant.json"),
        "{err}"
    );
    let o = run(&[
        "sweep",
        dir.join("pointer.json").to_str().unwrap(),
        "--out",
        "x",
        "--jobs",
        "0",
    ]);
    assert!(!o.status.success());
    assert!(text(&o.stderr).contains("--jobs"), "{}", text(&o.stderr));
    // --out onto a file: named as --out, nothing made
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let o = run(&[
        "sweep",
        six_variants(&dir).to_str().unwrap(),
        "--out",
        file.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let err = text(&o.stderr);
    assert!(err.contains("a-file: --out is not a folder"), "{err}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "x");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A variant whose run crashes is recorded as failed with its error, the others run, the
/// command says so and exits non-zero; a rerun keeps it failed unless `--retry-failed`.
#[cfg(unix)]
#[test]
fn a_crashing_variant_is_recorded_and_retried_on_request() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("crash");
    let sweep = dir.join("three.json");
    let file = serde_json::json!({
        "base": root().join("sweeps/calibration/slide_bounce.json"),
        "set": [{ "pointer": "/duration", "value": 0.05 }],
        "factors": [{ "name": "mu", "pointer": "/pairs/soft-board/friction", "values": [0.21, 0.31, 0.41] }],
        "metrics": [{ "name": "x0", "rod": 0, "column": "x_m", "at": 0.05 }]
    });
    std::fs::write(&sweep, file.to_string()).unwrap();
    // A stand-in for the binary that aborts (SIGABRT) on the variant with μ = 0.31.
    let fake = dir.join("crashing-rapier-rods");
    std::fs::write(
        &fake,
        format!(
            "#!/bin/sh\nif grep -q '0.31' scene.json; then echo 'error: simulated crash' >&2; kill -ABRT $$; fi\nexec '{}' \"$@\"\n",
            exe()
        ),
    )
    .unwrap();
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let out = dir.join("out");
    let args = [
        "sweep",
        sweep.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    let o = Command::new(exe())
        .args(args)
        .env("RAPIER_RODS_BIN", &fake)
        .output()
        .unwrap();
    assert!(
        !o.status.success(),
        "a sweep with a failed variant exits non-zero"
    );
    let err = text(&o.stderr);
    assert!(
        err.contains("1 failed, 0 not run") && err.contains("v0001"),
        "{err}"
    );
    let table = rows(&out.join("manifest.csv"));
    let status: Vec<&str> = table.iter().map(|r| r["status"].as_str()).collect();
    assert_eq!(status, ["done", "failed", "done"]);
    assert_eq!(table[1]["error"], "killed by signal 6: simulated crash");
    assert_eq!(table[1]["x0"], "");
    assert!(table[0]["x0"].parse::<f64>().is_ok());

    // Rerun: the failed variant stays failed, nothing runs.
    let o = run(&args);
    assert!(!o.status.success());
    assert!(
        text(&o.stdout).is_empty() && !text(&o.stderr).contains("to run"),
        "{}",
        text(&o.stderr)
    );
    // With --retry-failed (and the real binary) it runs, alone.
    let mut again = args.to_vec();
    again.push("--retry-failed");
    let o = run(&again);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("1 of 3 variants to run"),
        "{}",
        text(&o.stderr)
    );
    assert!(rows(&out.join("manifest.csv"))
        .iter()
        .all(|r| r["status"] == "done"));
    let _ = std::fs::remove_dir_all(&dir);
}
