//! The chute runner: a short run writes every file with consistent content, and single rods
//! on the 30° chute follow the analytic sliding and rolling solutions.

use rapier_rods::app::run::{run_scene, RunOptions};
use rapier_rods::app::scene::Scene;
use rapier_rods::RodShape;
use rapier_rods::{ContactModel, Material};
use std::path::Path;

const R: f64 = 1.98e-3;
const L: f64 = 117.04e-3;

fn options(model: ContactModel, out: Option<&Path>, duration: f64) -> RunOptions {
    RunOptions {
        model,
        out_dir: out.map(Path::to_path_buf),
        progress: false,
        progress_group: None,
        duration: Some(duration),
        label: None,
        ..RunOptions::default()
    }
}

#[test]
fn short_chute_run_writes_consistent_files() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scene = Scene::load(&root.join("scenes/chute_brass_a.json")).unwrap();
    for model in [ContactModel::Paper, ContactModel::Rapier] {
        let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join(format!("rapier-rods-chute-{model:?}"));
        let _ = std::fs::remove_dir_all(&dir);
        // not a multiple of the sample intervals (0.005 s, contacts 0.01 s): the last step is
        // sampled as the run's end
        let duration = if model == ContactModel::Paper {
            0.047
        } else {
            0.2
        };
        let run = run_scene(&scene, &options(model, Some(&dir), duration)).unwrap();
        for f in [
            "trajectory.csv",
            "contacts.csv",
            "summary.json",
            "x_history.png",
            "snapshots.png",
            "vtk/rods.pvd",
        ] {
            let meta = std::fs::metadata(dir.join(f)).unwrap_or_else(|_| panic!("{f} missing"));
            assert!(meta.len() > 0, "{f} empty");
        }
        // no temporary left behind
        for entry in std::fs::read_dir(&dir).unwrap() {
            let name = entry.unwrap().file_name().into_string().unwrap();
            assert!(
                !name.ends_with(".tmp") && !name.contains(".tmp."),
                "left {name}"
            );
        }
        let traj = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
        let rows: Vec<&str> = traj.lines().skip(1).collect();
        assert_eq!(
            rows.len(),
            run.times.len() * 6,
            "one row per rod per sample"
        );
        for row in &rows {
            let cols: Vec<f64> = row.split(',').map(|c| c.parse::<f64>().unwrap()).collect();
            assert_eq!(cols.len(), 15);
            assert!(cols.iter().all(|c| c.is_finite()));
        }
        // both tables sample the run's last step too (outputs.md): the contacts the run ends
        // with (the rods rest on the chute) are at the trajectory's last time
        let last_time = |file: &str| {
            let text = std::fs::read_to_string(dir.join(file)).unwrap();
            let row = text.lines().last().unwrap().to_string();
            row.split(',').next().unwrap().parse::<f64>().unwrap()
        };
        let end = last_time("trajectory.csv");
        assert!((end - duration).abs() < 0.01 * duration, "{end}");
        assert_eq!(last_time("contacts.csv"), end, "{model:?}");
        // the friction force: the DEM's at each contact; rapier's solver reports none at a
        // point (one friction constraint per manifold), so the field is empty, not 0
        let contacts = std::fs::read_to_string(dir.join("contacts.csv")).unwrap();
        let tangential: Vec<&str> = contacts
            .lines()
            .skip(1)
            .map(|row| row.split(',').nth(6).unwrap())
            .collect();
        assert!(!tangential.is_empty());
        // a rod first in every row, under either law (rapier's pairs may list the wall first)
        for row in contacts.lines().skip(1) {
            assert!(row.split(',').nth(1).unwrap().starts_with("rod"), "{row}");
        }
        match model {
            ContactModel::Paper => assert!(tangential.iter().all(|t| t.parse::<f64>().is_ok())),
            ContactModel::Rapier => assert!(tangential.iter().all(|t| t.is_empty())),
        }
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(summary["steps"].as_u64().unwrap(), run.summary.steps);
        // energy never grows: gravity is the only source, and it is in the total
        let (e0, emax) = (run.summary.energy_start, run.summary.energy_max);
        assert!(
            emax <= e0 + 1e-6 * e0.abs(),
            "{model:?}: energy rose from {e0} to {emax}"
        );
        if model == ContactModel::Paper {
            assert!(run.summary.contact_counts["cylinder_wall"] > 0);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

/// One free rod on the 30° ABS chute, μ = 0.3 < tan 30°.
fn single_rod(axis: [f64; 3]) -> Scene {
    Scene::from_json(&format!(
        r#"{{
        "name": "one rod",
        "materials": {{ "brass": "brass", "abs": "abs" }},
        "pairs": {{ "default": {{ "friction": 0.3, "restitution": 0.6 }} }},
        "chute": {{ "angle_deg": 30, "material": "abs", "length": 1.0, "width": 0.4 }},
        "rods": [ {{ "radius": {R}, "length": {L}, "material": "brass", "position": [0.1, 0.0, {R}], "axis": [{}, {}, {}] }} ],
        "time_step": "auto",
        "duration": 0.2,
        "output": {{ "sample_interval": 0.01 }}
    }}"#,
        axis[0], axis[1], axis[2]
    ))
    .unwrap()
}

#[test]
fn sliding_and_rolling_rods_follow_the_analytic_motion() {
    let g = 9.81;
    let t30 = 30f64.to_radians();
    let shape = RodShape {
        radius: R,
        length: L,
    };
    let m = shape.mass(Material::BRASS.density);
    let (_, i_axis) = shape.principal_inertia(Material::BRASS.density);
    let cases = [
        (
            "sliding",
            [1.0, 0.0, 0.0],
            g * (t30.sin() - 0.3 * t30.cos()),
        ),
        (
            "rolling",
            [0.0, 1.0, 0.0],
            g * t30.sin() / (1.0 + i_axis / (m * R * R)),
        ),
    ];
    for (name, axis, a) in cases {
        let run = run_scene(&single_rod(axis), &options(ContactModel::Paper, None, 0.2)).unwrap();
        for (t, x) in run.times.iter().zip(&run.x[0]).skip(5) {
            let expected = 0.1 + 0.5 * a * t * t;
            let travelled = x - 0.1;
            assert!(
                ((travelled - (expected - 0.1)) / (expected - 0.1)).abs() < 0.02,
                "{name} at t = {t}: travelled {travelled}, analytic {}",
                expected - 0.1
            );
        }
    }
}

/// Under rapier's contacts, rods poured after the start are named in `contacts.csv` as the
/// first rods are (`rodN`, first in their rows), not left unnamed.
#[test]
fn rapier_contacts_name_poured_rods() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scene = Scene::load(&root.join("tests/scenes/pour_sink.json")).unwrap();
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("rapier-rods-chute-rapier-pour");
    let _ = std::fs::remove_dir_all(&dir);
    run_scene(&scene, &options(ContactModel::Rapier, Some(&dir), 0.05)).unwrap();
    let contacts = std::fs::read_to_string(dir.join("contacts.csv")).unwrap();
    let rows: Vec<Vec<&str>> = contacts
        .lines()
        .skip(1)
        .map(|row| row.split(',').collect())
        .collect();
    // the pour's rods land on the block and on one another
    assert!(rows.len() > 5, "{contacts}");
    for row in &rows {
        assert!(row[1].starts_with("rod"), "{row:?}");
        assert!(
            row[2].starts_with("rod") || row[2].starts_with("wall"),
            "{row:?}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
