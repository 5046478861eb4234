//! `rapier-rods calibrate` recovers known parameters: x(t) of a soft rod that slides down a
//! chute into a fixed rod and bounces back (so that the chute's friction and the rods'
//! restitution both shape it), simulated at μ = 0.25 and e = 0.5, with seeded Gaussian noise
//! of 0.5 mm added, is fitted back within 2% of each value, and the reported uncertainty
//! covers the truth (within 2σ). Bad calibration files are refused naming the field.

use rapier_rods::app::calibrate::synthetic::write_measurement;
use std::path::{Path, PathBuf};
use std::process::Command;

const TRUE_MU: f64 = 0.25;
const TRUE_E: f64 = 0.5;
const NOISE_M: f64 = 5e-4;

fn exe() -> &'static str {
    env!("CARGO_BIN_EXE_rapier-rods")
}

fn scene() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("sweeps/calibration/slide_bounce.json")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("rapier-rods-calibrate-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// The "measurement": the scene run at the true values, rod 0's x at every sample plus noise.
fn measure(dir: &Path) -> PathBuf {
    let mut truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(scene()).unwrap()).unwrap();
    truth["pairs"]["soft-board"]["friction"] = TRUE_MU.into();
    truth["pairs"]["soft-soft"]["restitution"] = TRUE_E.into();
    let truth_path = dir.join("truth.json");
    std::fs::write(&truth_path, truth.to_string()).unwrap();
    let run = dir.join("truth");
    let o = Command::new(exe())
        .args([
            "run",
            truth_path.to_str().unwrap(),
            "--out",
            run.to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o.stderr));
    let measured = dir.join("measured.csv");
    let rows = write_measurement(
        &run.join("trajectory.csv"),
        &[0],
        &["x"],
        NOISE_M,
        7,
        &measured,
    )
    .unwrap();
    assert!(rows > 60, "{rows} samples");
    measured
}

fn calibration_file(dir: &Path, measured: &Path, bounds_mu: [f64; 2]) -> PathBuf {
    let file = serde_json::json!({
        "base": scene(),
        "measured": measured,
        "parameters": [
            { "name": "mu", "pointer": "/pairs/soft-board/friction", "bounds": bounds_mu },
            { "name": "e", "pointer": "/pairs/soft-soft/restitution", "bounds": [0.2, 0.9] }
        ],
        "fit": { "initial_points": 8, "seed": 1 }
    });
    let path = dir.join("calibration.json");
    std::fs::write(&path, serde_json::to_string_pretty(&file).unwrap()).unwrap();
    path
}

#[test]
fn calibration_recovers_friction_and_restitution() {
    let dir = scratch("fit");
    let measured = measure(&dir);
    let cal = calibration_file(&dir, &measured, [0.1, 0.5]);
    let out = dir.join("out");
    let o = Command::new(exe())
        .args([
            "calibrate",
            cal.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--jobs",
            "2",
            "--quiet",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o.stderr));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("calibration.json")).unwrap())
            .unwrap();
    assert_eq!(report["converged"], true, "{report}");
    for (k, truth) in [(0, TRUE_MU), (1, TRUE_E)] {
        let p = &report["parameters"][k];
        let (v, s) = (p["value"].as_f64().unwrap(), p["sigma"].as_f64().unwrap());
        let error = (v - truth) / truth;
        eprintln!(
            "{}: fitted {v:.5} ± {s:.5} (truth {truth}): error {:+.2}%, {:.2} σ",
            p["name"],
            error * 100.0,
            (v - truth).abs() / s
        );
        assert!(
            error.abs() < 0.02,
            "{}: {v} is {:.2}% from {truth}",
            p["name"],
            error * 100.0
        );
        assert!(
            (v - truth).abs() <= 2.0 * s,
            "{}: {v} ± {s} does not cover {truth} at 2σ",
            p["name"]
        );
        assert!(s > 0.0 && s < 0.02 * truth, "{}: σ = {s}", p["name"]);
    }
    // The scatter the fit leaves is the noise that was added.
    let sd = report["residual_sd_m"].as_f64().unwrap();
    eprintln!(
        "residual sd {sd:.3e} m for noise {NOISE_M:e} m; {} runs",
        report["runs"]
    );
    assert!((sd / NOISE_M - 1.0).abs() < 0.25, "residual sd {sd}");
    for f in [
        "calibration.md",
        "fit_x.png",
        "objective.png",
        "objective_map.png",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    // A rerun finds every run finished and gives the same fit.
    let again = Command::new(exe())
        .args([
            "calibrate",
            cal.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    assert!(again.status.success(), "{}", text(&again.stderr));
    assert_eq!(text(&again.stdout), text(&o.stdout));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_calibration_files_are_named() {
    let dir = scratch("bad");
    let measured = dir.join("m.csv");
    std::fs::write(&measured, "time,rod,x\n0,0,0.02\n0.1,0,0.03\n").unwrap();
    let cal = calibration_file(&dir, &measured, [0.5, 0.1]);
    let out = dir.join("o");
    let refused_run = |cal: &Path| {
        Command::new(exe())
            .args(["calibrate", cal.to_str().unwrap(), "--out"])
            .arg(&out)
            .output()
            .unwrap()
    };
    let o = refused_run(&cal);
    assert!(!o.status.success());
    let err = text(&o.stderr);
    assert!(
        err.contains("parameters[0].bounds") && err.contains("[0.5, 0.1]"),
        "{err}"
    );

    std::fs::write(&measured, "time,rod,x\n0,0,0.02\n9,0,0.03\n").unwrap();
    let cal = calibration_file(&dir, &measured, [0.1, 0.5]);
    let o = refused_run(&cal);
    let err = text(&o.stderr);
    assert!(
        !o.status.success() && err.contains("m.csv") && err.contains("time 9 s"),
        "{err}"
    );

    std::fs::write(&measured, "time,rod,y\n0,0,0.02\n").unwrap();
    let o = refused_run(&cal);
    let err = text(&o.stderr);
    assert!(
        !o.status.success() && err.contains("no column \"x\""),
        "{err}"
    );
    // a design that could only exhaust the memory
    std::fs::write(&measured, "time,rod,x\n0,0,0.02\n0.1,0,0.03\n").unwrap();
    let mut file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&cal).unwrap()).unwrap();
    file["fit"]["initial_points"] = serde_json::json!(10_000_000_000i64);
    std::fs::write(&cal, file.to_string()).unwrap();
    let o = refused_run(&cal);
    let err = text(&o.stderr);
    assert!(
        o.status.code() == Some(1)
            && err.contains("fit.initial_points = 10000000000")
            && err.contains("from 1 to 100000"),
        "{err}"
    );
    assert!(!dir.join("o").exists(), "nothing runs for a bad file");
    let _ = std::fs::remove_dir_all(&dir);
}
