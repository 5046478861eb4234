//! The command line: `laws --json` prints the documented object, bad flags and files get
//! errors that name them.

use std::process::Command;

fn cli() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rapier-rods"))
}

fn scene(name: &str) -> String {
    format!("{}/scenes/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// `rapier-rods laws SCENE --json` of a shipped scene, parsed; it must succeed.
fn laws_json(name: &str) -> serde_json::Value {
    let out = cli()
        .args(["laws", &scene(name), "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn laws_json_has_the_documented_shape() {
    let v = laws_json("chute_brass_a.json");
    let dt = v["time_step"].as_f64().unwrap();
    assert!(dt > 0.0 && dt < 1e-5);
    let pairs = v["pairs"].as_array().unwrap();
    let wall = pairs
        .iter()
        .find(|p| p["materials"] == serde_json::json!(["brass", "abs"]))
        .unwrap();
    assert_eq!(wall["patterns"]["cylinder_wall"]["law"], "linear");
    assert!(wall["patterns"]["cylinder_wall"]["c"].as_f64().unwrap() > 0.0);
    assert_eq!(wall["patterns"]["cap_wall"]["law"], "hertz");
    assert!(wall["patterns"]["cap_wall"]["alpha"].as_f64().unwrap() > 0.0);
    assert_eq!(wall["radius"].as_f64().unwrap(), 1.98e-3);
    assert_eq!(wall["young_modulus"][1].as_f64().unwrap(), 2.65e9);
    let rods = pairs
        .iter()
        .find(|p| p["materials"] == serde_json::json!(["brass", "brass"]))
        .unwrap();
    let inclined = &rods["patterns"]["inclined_cylinders"];
    for deg in ["90", "60", "45", "30", "15"] {
        assert!(inclined["k_at_deg"][deg].as_f64().unwrap() > 0.0);
    }
    // eq 14 at 90°: (2/3) sqrt(r) E / (1 - ν²)
    let k90 = 2.0 / 3.0 * 1.98e-3f64.sqrt() * 103e9 / (1.0 - 0.35 * 0.35);
    assert!((inclined["k_at_deg"]["90"].as_f64().unwrap() / k90 - 1.0).abs() < 1e-6);
    assert!(inclined["switch_angle_deg"].as_f64().unwrap() > 0.0);
    for (name, p) in rods["patterns"].as_object().unwrap() {
        assert!(p["contact_time"].as_f64().unwrap() > 0.0, "{name}");
        assert_eq!(p["restitution"].as_f64().unwrap(), 0.6, "{name}");
        // the chute's pairs have the paper's eq 7 and no rolling resistance: no springs
        assert!(
            p["tangential_time"].is_null() && p["rolling_time"].is_null(),
            "{name}"
        );
    }
}

#[test]
fn laws_lists_every_time_the_step_is_taken_from() {
    // Mindlin springs (the default): their half periods count towards the step, and the
    // shortest of all the listed times is the one the report gives
    let v = laws_json("bulk_packing.json");
    let mut times = Vec::new();
    for pair in v["pairs"].as_array().unwrap() {
        for (name, p) in pair["patterns"].as_object().unwrap() {
            let tangential = p["tangential_time"].as_f64();
            assert!(tangential.is_some_and(|t| t > 0.0), "{name}: {p}");
            times.push(p["contact_time"].as_f64().unwrap());
            times.extend(tangential);
            times.extend(p["rolling_time"].as_f64());
        }
    }
    let listed = times.into_iter().fold(f64::INFINITY, f64::min);
    let shortest = v["shortest_contact_time"].as_f64().unwrap();
    assert_eq!(
        listed, shortest,
        "the report's shortest time is not among those listed"
    );
}

#[test]
fn bad_flags_and_files_are_named() {
    let out = cli()
        .args(["run", &scene("chute_brass_a.json"), "--law", "stock"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--law") && err.contains("stock"), "{err}");

    let out = cli()
        .args(["run", &scene("chute_brass_a.json"), "--duration", "-1"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--duration") && err.contains("-1"), "{err}");

    let out = cli().args(["laws", "no/such/scene.json"]).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no/such/scene.json"), "{err}");

    // two scenes of one file name would share their run folders: refused before any run
    let tmp = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("rapier-rods-cli-compare");
    let _ = std::fs::remove_dir_all(&tmp);
    for sub in ["a", "b"] {
        std::fs::create_dir_all(tmp.join(sub)).unwrap();
        std::fs::copy(
            scene("chute_brass_a.json"),
            tmp.join(sub).join("scene.json"),
        )
        .unwrap();
    }
    let (a, b, out_dir) = (
        tmp.join("a/scene.json"),
        tmp.join("b/scene.json"),
        tmp.join("cmp"),
    );
    let out = cli()
        .args(["compare", a.to_str().unwrap(), b.to_str().unwrap(), "--out"])
        .arg(&out_dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("have the same name \"scene\"") && err.contains("a/scene.json"),
        "{err}"
    );
    assert!(!out_dir.exists(), "a run was made");

    // a bad value in the second scene: refused before the first scene runs, naming its file
    let good = std::fs::read_to_string(scene("chute_brass_a.json")).unwrap();
    let bad = good.replacen(
        r#"{ "position": [0.15, 0.04, 1.98e-3], "axis": [0, 1, 0] }"#,
        r#"{ "position": [0.15, 0.04, 1.98e-3], "axis": [0, 1, 0], "radius": -0.002 }"#,
        1,
    );
    assert_ne!(bad, good);
    let (first, second) = (tmp.join("good.json"), tmp.join("bad.json"));
    std::fs::write(&first, good).unwrap();
    std::fs::write(&second, bad).unwrap();
    let compare = |out_dir: &std::path::Path| {
        cli()
            .args(["compare", first.to_str().unwrap(), second.to_str().unwrap()])
            .args(["--duration", "0.002", "--out"])
            .arg(out_dir)
            .output()
            .unwrap()
    };
    let out = compare(&out_dir);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("bad.json: rods[1].radius = -0.002"), "{err}");
    assert!(!out_dir.exists(), "a run was made");
    // so is a second scene whose run folder holds an earlier run
    std::fs::write(&second, std::fs::read(&first).unwrap()).unwrap();
    let earlier = out_dir.join("bad_rapier");
    std::fs::create_dir_all(&earlier).unwrap();
    std::fs::write(earlier.join("summary.json"), "{}").unwrap();
    let out = compare(&out_dir);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("bad.json") && err.contains("holds an earlier run's files"),
        "{err}"
    );
    assert!(!out_dir.join("good_paper").exists(), "a run was made");
}
