//! Scene files: every bad input is refused with the field and the value named, a scene
//! round-trips through JSON, and the shipped scenes load, validate and build.

use rapier_rods::app::scene::{
    MaterialProps, MaterialSpec, PairSpec, RodSpec, Scene, SceneError, TimeStep, WallSpec,
    INITIAL_OVERLAP_TOLERANCE,
};
use rapier_rods::contact::geometry::{rod_rod_contact, RodAxis};
use rapier_rods::prelude::Vector;
use std::path::{Path, PathBuf};

const R: f64 = 1.98e-3;

/// Six brass rods lying across a 30° ABS chute, 5 cm apart; a custom material.
const BASE: &str = r#"{
  "name": "test",
  "materials": { "brass": "brass", "abs": "abs",
                 "mine": { "young_modulus": 2e9, "poisson_ratio": 0.3, "density": 1200 } },
  "pairs": { "default": { "friction": 0.3, "restitution": 0.6 },
             "brass-abs": { "friction": 0.25, "restitution": 0.5 } },
  "chute": { "angle_deg": 30, "material": "abs", "length": 0.6, "width": 0.3, "side_walls": true },
  "defaults": { "radius": 1.98e-3, "length": 117.04e-3, "material": "brass" },
  "rods": [
    { "position": [0.05, 0, 1.98e-3], "axis": [0, 1, 0] },
    { "position": [0.10, 0, 1.98e-3], "axis": [0, 2, 0] },
    { "position": [0.15, 0, 1.98e-3], "axis": [0, 1, 0], "velocity": [0.1, 0, 0] },
    { "position": [0.20, 0, 1.98e-3], "axis": [0, 1, 0] },
    { "position": [0.25, 0, 1.98e-3], "axis": [0, 1, 0], "fixed": true },
    { "radius": 2e-3, "length": 0.05, "material": "mine", "position": [0.30, 0, 2e-3],
      "angular_velocity": [0, 0, 1] }
  ],
  "time_step": "auto",
  "impact_speed": 1.0,
  "duration": 0.5
}"#;

fn base() -> Scene {
    Scene::from_json(BASE).expect("base scene parses")
}

/// The message of the error `build` gives; panics if the scene builds.
fn build_error(scene: &Scene) -> String {
    match scene.build() {
        Ok(_) => panic!("scene built, expected an error"),
        Err(e) => {
            assert!(
                scene.validate().is_err(),
                "validate must agree with build: {e}"
            );
            e.to_string()
        }
    }
}

fn assert_contains(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "message {msg:?} lacks {p:?}");
    }
}

#[test]
fn base_scene_builds_with_chute_gravity() {
    let s = base();
    s.validate().unwrap();
    let built = s.build().unwrap();
    assert_eq!(built.rods.len(), 6);
    assert_eq!(built.fixed, vec![false, false, false, false, true, false]);
    assert!(built.time_step > 0.0 && built.time_step < 1e-3);
    assert_eq!(built.time_step, built.world.time_step());
    assert!(built.warnings.is_empty(), "{:?}", built.warnings);
    let chute = built.chute.unwrap();
    assert_eq!(
        (chute.angle_deg, chute.length, chute.width),
        (30.0, 0.6, 0.3)
    );
    let g = built.world.physics.gravity;
    assert!(
        (g - Vector::new(4.905, 0.0, -8.495709211)).length() < 1e-6,
        "{g:?}"
    );
    // The axis [0, 2, 0] is normalised: rod 1 lies along y.
    let rot = *built.world.rod_body(built.rods[1]).rotation();
    assert!((rot * Vector::Z - Vector::Y).length() < 1e-12);
    // Initial velocity reaches the body.
    let v = built.world.rod_body(built.rods[2]).linvel();
    assert!((v - Vector::new(0.1, 0.0, 0.0)).length() < 1e-12);
}

#[test]
fn explicit_gravity_and_no_chute() {
    let mut s = base();
    s.gravity = Some([0.0, 0.0, -1.0]);
    let built = s.build().unwrap();
    assert_eq!(built.world.physics.gravity, Vector::new(0.0, 0.0, -1.0));
    s.gravity = None;
    s.chute = None;
    s.walls
        .push(WallSpec::plane([0.0; 3], [0.0, 0.0, 1.0], "abs"));
    let built = s.build().unwrap();
    assert_eq!(built.world.physics.gravity, Vector::new(0.0, 0.0, -9.81));
    assert!(built.chute.is_none());
}

#[test]
fn round_trip_through_json() {
    let s = base();
    let text = s.to_json_pretty();
    assert_eq!(Scene::from_json(&text).unwrap(), s);
    let mut t = base();
    t.time_step = TimeStep::Seconds(1.5e-7);
    t.gravity = Some([1.0, 2.0, -3.0]);
    t.materials.insert(
        "other".into(),
        MaterialSpec::Custom(MaterialProps {
            young_modulus: 1e9,
            poisson_ratio: 0.25,
            density: 999.5,
        }),
    );
    t.dem =
        serde_json::from_str(r#"{"line_law": "exact", "contact_end": "tensile", "margin": 1e-4}"#)
            .unwrap();
    assert_eq!(Scene::from_json(&t.to_json_pretty()).unwrap(), t);
}

#[test]
fn negative_radius() {
    let mut s = base();
    s.rods[3].radius = Some(-0.001);
    let m = build_error(&s);
    assert_contains(
        &m,
        &["rods[3].radius = -0.001", "positive length in metres"],
    );
}

#[test]
fn bad_defaults_are_named_as_defaults() {
    let mut s = base();
    s.defaults.as_mut().unwrap().length = Some(-2.0);
    assert_contains(&build_error(&s), &["defaults.length = -2", ">= 0"]);
}

#[test]
fn missing_radius_without_default() {
    let mut s = base();
    s.defaults = None;
    let m = build_error(&s);
    assert_contains(&m, &["rods[0].radius", "defaults.radius"]);
}

#[test]
fn unknown_material() {
    let mut s = base();
    s.rods[1].material = Some("steel".into());
    let m = build_error(&s);
    assert_contains(
        &m,
        &[
            "rods[1].material = \"steel\"",
            "unknown material",
            "brass",
            "abs",
        ],
    );
}

#[test]
fn unknown_chute_and_wall_material() {
    let mut s = base();
    s.chute.as_mut().unwrap().material = "wood".into();
    assert_contains(
        &build_error(&s),
        &["chute.material = \"wood\"", "unknown material"],
    );
    let mut s = base();
    s.walls
        .push(WallSpec::plane([0.0; 3], [-1.0, 0.0, 0.0], "glass"));
    assert_contains(&build_error(&s), &["walls[0].material = \"glass\""]);
}

#[test]
fn unknown_preset() {
    let mut s = base();
    s.materials
        .insert("steel".into(), MaterialSpec::Preset("steel".into()));
    assert_contains(
        &build_error(&s),
        &["materials.steel = \"steel\"", "unknown preset"],
    );
}

#[test]
fn restitution_out_of_range() {
    let mut s = base();
    s.pairs.get_mut("brass-abs").unwrap().restitution = 1.3;
    let m = build_error(&s);
    assert_contains(&m, &["pairs.brass-abs.restitution = 1.3", "(0, 1]"]);
}

#[test]
fn negative_friction_on_default_pair() {
    let mut s = base();
    s.pairs.get_mut("default").unwrap().friction = -0.1;
    assert_contains(&build_error(&s), &["pairs.default.friction = -0.1"]);
}

#[test]
fn unknown_and_duplicate_pair_keys() {
    let mut s = base();
    s.pairs
        .insert("brass-steel".into(), PairSpec::new(0.1, 0.5));
    assert_contains(
        &build_error(&s),
        &["pairs = \"brass-steel\"", "known: abs, brass, mine"],
    );
    let mut s = base();
    s.pairs.insert("abs-brass".into(), PairSpec::new(0.1, 0.5));
    assert_contains(
        &build_error(&s),
        &[
            "pairs = \"",
            "\"abs-brass\"",
            "same pair as",
            "\"brass-abs\"",
        ],
    );
}

/// JSON allows a key twice; a map would keep the last one silently (the rods named brass
/// would be acrylic), so a name given twice is refused with its place in the file.
#[test]
fn a_material_or_pair_given_twice_is_refused() {
    let twice = BASE.replace(
        "\"brass\": \"brass\"",
        "\"brass\": \"brass\", \"brass\": \"acrylic\"",
    );
    let pairs = BASE.replace(
        "\"brass-abs\": { \"friction\": 0.25, \"restitution\": 0.5 }",
        "\"brass-abs\": { \"friction\": 0.25, \"restitution\": 0.5 }, \
         \"brass-abs\": { \"friction\": 0.9, \"restitution\": 0.2 }",
    );
    for (text, needles) in [
        (twice, ["materials", "\"brass\" is given twice", "line 3"]),
        (pairs, ["pairs", "\"brass-abs\" is given twice", "line "]),
    ] {
        assert_ne!(text, BASE, "the replacement found its text");
        let e = Scene::from_json(&text).unwrap_err();
        assert!(matches!(e, SceneError::Json { .. }), "{e}");
        assert_contains(&e.to_string(), &needles);
    }
}

#[test]
fn poisson_ratio_out_of_range() {
    let mut s = base();
    s.materials.insert(
        "mine".into(),
        MaterialSpec::Custom(MaterialProps {
            young_modulus: 2e9,
            poisson_ratio: 0.5,
            density: 1200.0,
        }),
    );
    let m = build_error(&s);
    assert_contains(&m, &["materials.mine.poisson_ratio = 0.5", "(-1, 0.5)"]);
}

#[test]
fn time_step_above_stability_limit() {
    let mut s = base();
    s.time_step = TimeStep::Seconds(0.001);
    let m = build_error(&s);
    assert_contains(&m, &["time_step = 0.001", "exceeds the stability limit"]);
}

#[test]
fn time_step_given_in_seconds() {
    let auto = base().build().unwrap().time_step;
    let mut s = base();
    s.time_step = TimeStep::Seconds(0.5 * auto);
    let built = s.build().unwrap();
    assert_eq!(built.time_step, 0.5 * auto);
    assert_eq!(built.world.time_step(), 0.5 * auto);
    assert!(built.warnings.is_empty());
    // Longer than automatic but within the limit: built, with a warning.
    s.time_step = TimeStep::Seconds(1.5 * auto);
    let built = s.build().unwrap();
    assert_eq!(built.warnings.len(), 1, "{:?}", built.warnings);
    s.time_step = TimeStep::Seconds(-1e-7);
    assert_contains(&build_error(&s), &["time_step = -0.0000001", "positive"]);
}

#[test]
fn zero_duration() {
    let mut s = base();
    s.duration = 0.0;
    assert_contains(
        &build_error(&s),
        &["duration = 0:", "positive number of seconds"],
    );
}

#[test]
fn bad_output_interval_and_impact_speed() {
    let mut s = base();
    s.output.vtk_interval = -1.0;
    assert_contains(&build_error(&s), &["output.vtk_interval = -1"]);
    let mut s = base();
    s.impact_speed = Some(0.0);
    assert_contains(&build_error(&s), &["impact_speed = 0", "m/s"]);
}

#[test]
fn interpenetrating_rods() {
    let mut s = base();
    let p = s.rods[2].position;
    // Parallel rods 0.8 mm closer than touching.
    s.rods[4].position = [p[0] + 2.0 * R - 0.8e-3, p[1], p[2]];
    let m = build_error(&s);
    assert_contains(
        &m,
        &[
            "rods[4].position = [",
            "rods[2] and rods[4] interpenetrate by 0.800 mm",
            "tolerance 1e-6 m",
        ],
    );
}

#[test]
fn touching_rods_are_accepted() {
    let mut s = base();
    let p = s.rods[2].position;
    s.rods[3].position = [p[0] + 2.0 * R, p[1], p[2]];
    s.build().unwrap();
    // Within the tolerance.
    s.rods[3].position = [p[0] + 2.0 * R - 0.5 * INITIAL_OVERLAP_TOLERANCE, p[1], p[2]];
    s.build().unwrap();
}

#[test]
fn zero_axis() {
    let mut s = base();
    s.rods[0].axis = Some([0.0, 0.0, 0.0]);
    assert_contains(
        &build_error(&s),
        &["rods[0].axis = [0, 0, 0]: must be non-zero"],
    );
}

#[test]
fn zero_wall_normal() {
    let mut s = base();
    s.walls.push(WallSpec::plane([0.0; 3], [0.0; 3], "abs"));
    assert_contains(
        &build_error(&s),
        &["walls[0].normal = [0, 0, 0]: must be non-zero"],
    );
}

#[test]
fn rod_below_the_chute() {
    let mut s = base();
    s.rods[1].position[2] = 1e-3;
    let m = build_error(&s);
    assert_contains(
        &m,
        &[
            "rods[1].position = [0.1, 0, 0.001]",
            "penetrates the chute",
            "0.980 mm",
        ],
    );
}

#[test]
fn tilted_rod_through_the_chute() {
    let mut s = base();
    // Centre at z = r, tilted 10°: one cap digs in.
    s.rods[0].axis = Some([0.0, 10f64.to_radians().cos(), 10f64.to_radians().sin()]);
    assert_contains(
        &build_error(&s),
        &["rods[0].position", "penetrates the chute"],
    );
}

#[test]
fn rod_into_a_side_wall_or_an_extra_wall() {
    let mut s = base();
    // Rod 0 along y, centred at y = 0.1: its cap reaches y = 0.1 + 0.0585 + r > 0.15.
    s.rods[0].position[1] = 0.1;
    assert_contains(
        &build_error(&s),
        &["rods[0].position", "side wall y = 0.15 m"],
    );
    let mut s = base();
    s.walls
        .push(WallSpec::plane([0.251, 0.0, 0.0], [-1.0, 0.0, 0.0], "abs"));
    assert_contains(
        &build_error(&s),
        &[
            "rods[4].position = [0.25, 0, 0.00198]",
            "penetrates walls[0] by 0.980 mm",
        ],
    );
}

#[test]
fn rod_off_the_chute() {
    let mut s = base();
    s.rods[5].position[0] = 0.7;
    assert_contains(
        &build_error(&s),
        &["rods[5].position = [0.7, 0, 0.002]", "chute.length"],
    );
}

#[test]
fn fixed_rod_with_velocity() {
    let mut s = base();
    s.rods[4].velocity = Some([1.0, 0.0, 0.0]);
    assert_contains(&build_error(&s), &["rods[4].velocity = [1, 0, 0]", "fixed"]);
}

#[test]
fn non_finite_numbers() {
    let mut s = base();
    s.gravity = Some([f64::NAN, 0.0, 0.0]);
    assert_contains(&build_error(&s), &["gravity = [NaN, 0, 0]", "finite"]);
    let mut s = base();
    s.rods[2].position[1] = f64::INFINITY;
    assert_contains(
        &build_error(&s),
        &["rods[2].position = [0.15, inf, 0.00198]"],
    );
    let mut s = base();
    s.rods[2].length = Some(f64::NAN);
    assert_contains(&build_error(&s), &["rods[2].length = NaN"]);
    let mut s = base();
    s.duration = f64::INFINITY;
    assert_contains(&build_error(&s), &["duration = inf"]);
    let mut s = base();
    s.chute.as_mut().unwrap().angle_deg = f64::NAN;
    assert_contains(&build_error(&s), &["chute.angle_deg = NaN"]);
    let mut s = base();
    s.pairs.get_mut("brass-abs").unwrap().restitution = f64::NAN;
    assert_contains(&build_error(&s), &["pairs.brass-abs.restitution = NaN"]);
    let mut s = base();
    s.rods[0].angular_velocity = Some([0.0, f64::NEG_INFINITY, 0.0]);
    assert_contains(
        &build_error(&s),
        &["rods[0].angular_velocity = [0, -inf, 0]"],
    );
    // A number too large for f64 in the file is a parse error, not an infinity.
    let text = BASE.replace("\"duration\": 0.5", "\"duration\": 1e999");
    assert!(matches!(
        Scene::from_json(&text),
        Err(SceneError::Json { .. })
    ));
}

#[test]
fn no_rods() {
    let mut s = base();
    s.rods.clear();
    assert_contains(&build_error(&s), &["rods = []", "at least one rod"]);
}

#[test]
fn unknown_field_is_reported() {
    let text = BASE.replace("\"radius\": 2e-3", "\"radiuss\": 2e-3");
    let expected_line = text.lines().position(|l| l.contains("radiuss")).unwrap() + 1;
    let e = Scene::from_json(&text).unwrap_err();
    let m = e.to_string();
    assert_contains(
        &m,
        &["unknown field `radiuss`", &format!("line {expected_line}")],
    );
    match e {
        SceneError::Json { line, .. } => assert_eq!(line, expected_line),
        other => panic!("{other}"),
    }
    let text = BASE.replace("\"side_walls\"", "\"sidewalls\"");
    assert_contains(
        &Scene::from_json(&text).unwrap_err().to_string(),
        &["unknown field `sidewalls`"],
    );
    let text = BASE.replace("\"density\": 1200", "\"density\": 1200, \"colour\": 1");
    assert_contains(
        &Scene::from_json(&text).unwrap_err().to_string(),
        &["unknown field `colour`"],
    );
    let text = BASE.replace("\"duration\": 0.5", "\"duration\": 0.5, \"extra\": true");
    assert_contains(
        &Scene::from_json(&text).unwrap_err().to_string(),
        &["unknown field `extra`"],
    );
}

#[test]
fn missing_field_is_reported() {
    let text = BASE.replace(",\n  \"duration\": 0.5", "");
    assert_contains(
        &Scene::from_json(&text).unwrap_err().to_string(),
        &["missing field `duration`"],
    );
    let text = BASE.replace("\"position\": [0.20, 0, 1.98e-3], ", "");
    assert_contains(
        &Scene::from_json(&text).unwrap_err().to_string(),
        &["missing field `position`"],
    );
}

#[test]
fn bad_variants_and_types_are_reported() {
    let text = BASE.replace(
        "\"duration\": 0.5",
        "\"duration\": 0.5, \"dem\": {\"contact_end\": \"sticky\"}",
    );
    assert_contains(
        &Scene::from_json(&text).unwrap_err().to_string(),
        &["unknown variant `sticky`"],
    );
    let text = BASE.replace(
        "\"duration\": 0.5",
        "\"duration\": 0.5, \"dem\": {\"line_law\": {\"fitted\": {\"max_line_load\": 5, \"x\": 1}}}",
    );
    assert_contains(
        &Scene::from_json(&text).unwrap_err().to_string(),
        &["unknown field `x`"],
    );
    let text = BASE.replace("\"time_step\": \"auto\"", "\"time_step\": \"fast\"");
    assert_contains(
        &Scene::from_json(&text).unwrap_err().to_string(),
        &["\"fast\"", "time_step: \"auto\" or a number of seconds"],
    );
    let text = BASE.replace("[0.05, 0, 1.98e-3]", "[0.05, 0]");
    assert_contains(
        &Scene::from_json(&text).unwrap_err().to_string(),
        &["invalid length 2"],
    );
    let text = BASE.replace("\"brass\": \"brass\"", "\"brass\": 3");
    assert_contains(
        &Scene::from_json(&text).unwrap_err().to_string(),
        &["preset name"],
    );
    assert!(matches!(
        Scene::from_json("{"),
        Err(SceneError::Json { .. })
    ));
    assert!(matches!(Scene::from_json(""), Err(SceneError::Json { .. })));
    // not an object: said so, where it starts (serde alone would read the array as the
    // scene's fields and name their types)
    let e = Scene::from_json("\n  [1, 2]").unwrap_err().to_string();
    assert_eq!(
        e,
        "a scene is a JSON object ({ ... }), not a text starting with '[' at line 2 column 3"
    );
    // a file cut short: no "?" for a field
    let e = Scene::from_json(r#"{"name": "x","#)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("EOF while parsing"), "{e}");
    // inside a rod: the rod is named
    let e = Scene::from_json(r#"{"rods": [{"length": 1,"#)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("rods[0]: EOF while parsing"), "{e}");
}

#[test]
fn dem_settings_reach_the_world() {
    let text = BASE.replace(
        "\"duration\": 0.5",
        "\"duration\": 0.5, \"dem\": {\"line_law\": \"exact\", \"contact_end\": \"tensile\"}",
    );
    let built = Scene::from_json(&text).unwrap().build().unwrap();
    let settings = built.world.dem.settings();
    assert_eq!(settings.line_law, rapier_rods::prelude::LineLaw::Exact);
    assert_eq!(
        settings.contact_end,
        rapier_rods::prelude::ContactEnd::Tensile
    );
    let mut s = base();
    s.dem.line_law = rapier_rods::app::scene::LineLawSpec::Fitted { max_line_load: 0.0 };
    assert_contains(&build_error(&s), &["dem.line_law.fitted.max_line_load = 0"]);
}

#[test]
fn load_names_the_file() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("rapier-rods-scene-test");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.json");
    std::fs::write(&path, BASE.replace("\"radius\": 2e-3", "\"radiuss\": 2e-3")).unwrap();
    let m = Scene::load(&path).unwrap_err().to_string();
    assert_contains(
        &m,
        &[&path.display().to_string(), "unknown field `radiuss`"],
    );
    let missing = dir.join("none.json");
    let e = Scene::load(&missing).unwrap_err();
    assert!(matches!(e, SceneError::Io { .. }));
    assert_contains(&e.to_string(), &["cannot read", "none.json"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

fn shipped_scenes() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    v.sort();
    v
}

#[test]
fn shipped_scenes_load_validate_and_build() {
    let scenes = shipped_scenes();
    for material in ["brass", "acrylic"] {
        for arrangement in ["a", "b", "c"] {
            let name = format!("chute_{material}_{arrangement}.json");
            assert!(
                scenes.iter().any(|p| p.ends_with(&name)),
                "{name} missing from scenes/"
            );
        }
    }
    for path in &scenes {
        let s = Scene::load(path).unwrap_or_else(|e| panic!("{e}"));
        s.validate()
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let built = s.build().unwrap();
        assert!(
            built.warnings.is_empty(),
            "{}: {:?}",
            path.display(),
            built.warnings
        );
        assert!(built.time_step > 0.0);
        assert_eq!(Scene::from_json(&s.to_json_pretty()).unwrap(), s);
        let stem = path.file_stem().unwrap().to_string_lossy().to_string();
        if !stem.starts_with("chute_") {
            continue;
        }
        // The paper's chute: six rods, two fixed, ABS at 30°, 0.6 s.
        assert_eq!(built.rods.len(), 6, "{stem}");
        assert_eq!(built.fixed.iter().filter(|f| **f).count(), 2, "{stem}");
        let chute = built.chute.unwrap();
        assert_eq!(
            (chute.angle_deg, chute.length, chute.width),
            (30.0, 0.6, 0.3)
        );
        assert_eq!(s.duration, 0.6);
        assert_eq!(s.time_step, TimeStep::Auto);
        // Every rod lies on the chute (z = r), and no two touch at the start.
        let axes: Vec<RodAxis> = s
            .rods
            .iter()
            .map(|r: &RodSpec| {
                let radius = r.radius.or(s.defaults.as_ref().unwrap().radius).unwrap();
                let length = r.length.or(s.defaults.as_ref().unwrap().length).unwrap();
                let a = r.axis.unwrap_or([1.0, 0.0, 0.0]);
                assert_eq!(r.position[2], radius, "{stem}");
                assert_eq!(a[2], 0.0, "{stem}");
                RodAxis {
                    center: Vector::new(r.position[0], r.position[1], r.position[2]),
                    axis: Vector::new(a[0], a[1], a[2]).normalize(),
                    half_length: 0.5 * length,
                    radius,
                }
            })
            .collect();
        for i in 0..axes.len() {
            for j in i + 1..axes.len() {
                assert!(
                    rod_rod_contact(
                        &axes[i],
                        &axes[j],
                        rapier_rods::contact::Junctions::Paper,
                        0.0
                    )
                    .is_none(),
                    "{stem}: rods[{i}] and rods[{j}] touch"
                );
            }
        }
    }
}

/// The example of the module documentation parses and builds.
#[test]
fn module_doc_example_builds() {
    let src =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/app/scene.rs"))
            .unwrap();
    let json: String = src
        .lines()
        .skip_while(|l| l.trim() != "//! ```json")
        .skip(1)
        .take_while(|l| l.trim() != "//! ```")
        .map(|l| l.strip_prefix("//!").unwrap_or(l).to_string() + "\n")
        .collect();
    assert!(json.contains("\"rods\""), "example not found");
    let s = Scene::from_json(&json).unwrap_or_else(|e| panic!("{e}\n{json}"));
    let built = s.build().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(built.rods.len(), 3);
    assert_eq!(built.fixed, vec![false, true, false]);
}

/// An edit of the base scene.
type Change = Box<dyn Fn(&mut Scene)>;

/// Extreme but finite values give an error or a world, never a panic.
#[test]
fn extreme_values_do_not_panic() {
    let cases: Vec<Change> = vec![
        Box::new(|s| s.rods[0].radius = Some(1e300)),
        Box::new(|s| s.rods[0].radius = Some(1e-300)),
        Box::new(|s| s.rods[0].length = Some(1e300)),
        Box::new(|s| s.rods[0].length = Some(0.0)),
        Box::new(|s| s.rods[0].axis = Some([1e300, 1e300, 0.0])),
        Box::new(|s| s.rods[0].axis = Some([0.0, 0.0, -1e-300])),
        Box::new(|s| s.rods[0].velocity = Some([1e300, 0.0, 0.0])),
        Box::new(|s| s.rods[0].angular_velocity = Some([0.0, 1e300, 0.0])),
        Box::new(|s| s.rods[0].position = [1e-300, 1e300, 1e300]),
        Box::new(|s| s.duration = 1e300),
        Box::new(|s| s.impact_speed = Some(1e300)),
        Box::new(|s| s.impact_speed = Some(1e-300)),
        Box::new(|s| s.gravity = Some([1e300, -1e300, 1e300])),
        Box::new(|s| s.time_step = TimeStep::Seconds(1e-300)),
        Box::new(|s| s.chute.as_mut().unwrap().angle_deg = 89.999_999),
        Box::new(|s| s.chute.as_mut().unwrap().width = 1e-300),
        Box::new(|s| s.chute.as_mut().unwrap().length = 1e300),
        Box::new(|s| s.pairs.get_mut("brass-abs").unwrap().restitution = 1e-300),
        Box::new(|s| s.pairs.get_mut("brass-abs").unwrap().friction = 1e300),
        Box::new(|s| {
            s.materials.insert(
                "mine".into(),
                MaterialSpec::Custom(MaterialProps {
                    young_modulus: 1e300,
                    poisson_ratio: -0.999_999,
                    density: 1e-300,
                }),
            );
        }),
        Box::new(|s| {
            s.materials.clear();
        }),
        Box::new(|s| {
            s.materials
                .insert("a-b".into(), MaterialSpec::Preset("abs".into()));
        }),
        Box::new(|s| {
            s.pairs.insert("-".into(), PairSpec::new(0.1, 0.5));
        }),
        Box::new(|s| s.dem.skin = Some(1e300)),
    ];
    for (i, change) in cases.iter().enumerate() {
        let mut s = base();
        change(&mut s);
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            s.build().map(|_| ()).map_err(|e| e.to_string())
        }));
        assert!(r.is_ok(), "case {i} panicked");
    }
}

/// A skin that is not a positive length is refused under both its names, whichever the
/// scene wrote: serde's alias does not say which key it came from.
#[test]
fn a_bad_skin_is_named_with_its_alias() {
    for key in ["skin", "margin"] {
        let mut v: serde_json::Value = serde_json::from_str(BASE).unwrap();
        v["dem"] = serde_json::json!({ key: -1e-4 });
        let m = build_error(&Scene::from_json(&v.to_string()).unwrap());
        assert_contains(
            &m,
            &["dem.skin (alias dem.margin) = -0.0001", "positive length"],
        );
    }
}

/// An axis-angle rotation whose angle overflows (or is too large to keep the orientation)
/// is refused naming its field, for a wall and for a box an insertion avoids; a turn of
/// several revolutions is still a rotation.
#[test]
fn rotations_too_large_to_mean_an_orientation_are_refused() {
    let with = |walls: serde_json::Value, insert: serde_json::Value| {
        let mut v: serde_json::Value = serde_json::from_str(BASE).unwrap();
        v["walls"] = walls;
        v["insert"] = insert;
        Scene::from_json(&v.to_string()).unwrap()
    };
    let wall = |rotation: [f64; 3]| {
        serde_json::json!([{ "cuboid": { "half_extents": [0.1, 0.1, 0.1] },
                             "position": [5, 5, 5], "rotation": rotation, "material": "abs" }])
    };
    let m = build_error(&with(wall([1e300, 0.0, 0.0]), serde_json::json!([])));
    assert_contains(&m, &["walls[0].rotation = [1e300, 0, 0]", "at most 1e6"]);
    let m = build_error(&with(wall([0.0, 2e6, 0.0]), serde_json::json!([])));
    assert_contains(
        &m,
        &["walls[0].rotation = [0, 2000000, 0]", "turn of 2e6 rad"],
    );
    let insert = serde_json::json!([{
        "region": { "box": { "min": [0.4, -0.1, 0.01], "max": [0.5, 0.1, 0.05] } }, "count": 1,
        "rods": { "radius": 1e-3, "length": 0.01, "material": "brass" },
        "avoid": [ { "box": { "center": [0, 0, 0], "half_extents": [1, 1, 1], "rotation": [0, 0, 1e300] } } ] }]);
    let m = build_error(&with(serde_json::json!([]), insert));
    assert_contains(&m, &["insert[0].avoid[0].box.rotation", "at most 1e6"]);
    // three and a half turns
    assert!(with(wall([0.0, 0.0, 22.0]), serde_json::json!([]))
        .build()
        .is_ok());
    // a plane has no rotation to give: the field is named, with no value to print
    let plane = serde_json::json!([{ "point": [0, 0, -1], "normal": [0, 0, 1],
                                     "rotation": [0, 0, 1], "material": "abs" }]);
    let m = build_error(&with(plane, serde_json::json!([])));
    assert_eq!(
        m,
        "walls[0].rotation: may not be given: a plane is placed by its point and normal"
    );
}

/// A file the scene names that cannot be read is named by its field, once; so are a packing
/// file's line and column, and an insertion given both a count and a volume fraction names
/// both values as the scene wrote them.
#[test]
fn files_and_amounts_are_named_by_their_fields() {
    let with = |key: &str, value: serde_json::Value| {
        let mut v: serde_json::Value = serde_json::from_str(BASE).unwrap();
        v[key] = value;
        Scene::from_json(&v.to_string()).unwrap()
    };
    let built = |s: Scene| match s.build() {
        Ok(_) => panic!("scene built, expected an error"),
        Err(e) => e.to_string(),
    };
    let missing = "/nonexistent/dir/part";
    let m = built(with(
        "walls",
        serde_json::json!([{ "stl": { "path": format!("{missing}.stl") }, "material": "abs" }]),
    ));
    assert!(
        m.starts_with(&format!("walls[0].stl.path = {missing}.stl: ")),
        "{m}"
    );
    let m = built(with(
        "packing",
        serde_json::json!({ "read": format!("{missing}.csv") }),
    ));
    assert!(
        m.starts_with(&format!("packing.read = {missing}.csv: cannot read: ")),
        "{m}"
    );
    assert_eq!(m.matches(missing).count(), 1, "{m}");
    let csv = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("rapier-rods-scene-test-bad-packing.csv");
    std::fs::write(&csv, "x,y\n1,2\n").unwrap();
    let m = built(with(
        "packing",
        serde_json::json!({ "read": csv.to_str().unwrap() }),
    ));
    std::fs::remove_file(&csv).unwrap();
    assert!(m.ends_with(": line 1, column z: missing column"), "{m}");
    let m = built(with(
        "insert",
        serde_json::json!([{
            "region": { "box": { "min": [0.4, -0.1, 0.01], "max": [0.5, 0.1, 0.05] } },
            "count": 30, "volume_fraction": 0.1,
            "rods": { "radius": 1e-3, "length": 0.01, "material": "brass" } }]),
    ));
    assert_contains(
        &m,
        &[
            "insert[0].count = 30 with volume_fraction = 0.1",
            "exactly one",
        ],
    );
}

/// A shipped packing is a settled bed, so it starts as one: over its first steps every
/// overlap is that of rest, under the guards' 5% of the smaller radius (the default warning;
/// the static Hertz overlap under the weight of the silo's column is about 0.7% of r for a
/// mean contact). The packing shipped before this test, settled at a tenth of the scene's
/// modulus, had two crossed rods 6.8% of r into each other (0.157 N, some 380 rod weights)
/// and fails it at step 1.
#[test]
fn shipped_packings_start_settled() {
    use rapier_rods::app::run::{GuardSpec, RodTable};
    let warning = GuardSpec::default().overlap_warning;
    let mut checked = 0;
    for path in shipped_scenes() {
        let s = Scene::load(&path).unwrap();
        if s.packing.as_ref().and_then(|p| p.read.as_ref()).is_none() {
            continue;
        }
        let mut world = s.build().unwrap().world;
        // the guard's own scale of an overlap: the smaller radius of the two bodies
        let rods = RodTable::of(&world);
        for step in 1..=10 {
            world.step();
            assert!(
                !world.dem.contacts().is_empty(),
                "{}: no contacts",
                path.display()
            );
            for c in world.dem.contacts() {
                let r = rods.contact_radius(c.rod1, c.other);
                assert!(
                    c.forces.overlap < warning * r,
                    "{}: step {step}, rod {} and {:?} overlap by {:.3e} m, {:.1}% of r",
                    path.display(),
                    c.rod1,
                    c.other,
                    c.forces.overlap,
                    100.0 * c.forces.overlap / r
                );
            }
        }
        checked += 1;
    }
    assert!(checked > 0, "no shipped scene reads a packing");
}
