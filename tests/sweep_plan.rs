//! Expanding sweep files without running anything: how designs combine, what ids and values
//! the variants get, that the same file always gives the same variants, and what the errors
//! name.

use rapier_rods::app::sweep::load_plan;
use rapier_rods::app::sweep::plan::{value_text, Plan};
use serde_json::{json, Value};
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Writes `sweep` into a fresh folder and expands it. The folder is unique to the call: tests run
/// in parallel and two of them may expand plans of the same name.
fn expand(name: &str, sweep: Value) -> Result<Plan, String> {
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("rapier-rods-plan-{name}-{call}"));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("sweep.json");
    std::fs::write(&path, sweep.to_string()).unwrap();
    let plan = load_plan(&path).map_err(|e| e.to_string());
    let _ = std::fs::remove_dir_all(&dir);
    plan
}

fn base() -> PathBuf {
    root().join("sweeps/calibration/slide_bounce.json")
}

fn column<'a>(plan: &'a Plan, name: &str) -> Vec<&'a Value> {
    let k = plan.columns.iter().position(|c| c == name).unwrap();
    plan.variants.iter().map(|v| &v.params[k]).collect()
}

#[test]
fn grid_crosses_every_level_with_the_last_factor_fastest() {
    let plan = expand(
        "grid",
        json!({ "base": base(), "factors": [
            { "name": "mu", "pointer": "/pairs/*/friction", "values": [0.2, 0.3] },
            { "name": "speed", "pointer": "/rods/0/velocity", "values": [[0, 0, 0], [0.1, 0, 0], [0.2, 0, 0]] }
        ]}),
    )
    .unwrap();
    assert_eq!(plan.variants.len(), 6);
    let ids: Vec<&str> = plan.variants.iter().map(|v| v.id.as_str()).collect();
    assert_eq!(ids, ["v0000", "v0001", "v0002", "v0003", "v0004", "v0005"]);
    let mu: Vec<String> = column(&plan, "mu").into_iter().map(value_text).collect();
    assert_eq!(mu, ["0.2", "0.2", "0.2", "0.3", "0.3", "0.3"]);
    assert_eq!(value_text(column(&plan, "speed")[4]), "[0.1,0,0]");
    // The wildcard reached every pair of the scene.
    let v = &plan.variants[3].scene;
    for pair in ["default", "soft-board", "soft-soft"] {
        assert_eq!(v["pairs"][pair]["friction"], json!(0.3), "{pair}");
    }
    assert_eq!(v["rods"][0]["velocity"], json!([0, 0, 0]));
}

#[test]
fn list_zips_the_factors() {
    let plan = expand(
        "list",
        json!({ "base": base(), "design": "list", "factors": [
            { "name": "mu", "pointer": "/pairs/soft-board/friction", "values": [0.2, 0.3, 0.4] },
            { "name": "e", "pointer": "/pairs/soft-soft/restitution", "values": [0.5, 0.6, 0.7] }
        ]}),
    )
    .unwrap();
    assert_eq!(plan.variants.len(), 3);
    assert_eq!(
        plan.variants[2].scene["pairs"]["soft-board"]["friction"],
        json!(0.4)
    );
    assert_eq!(
        plan.variants[2].scene["pairs"]["soft-soft"]["restitution"],
        json!(0.7)
    );
    let err = expand(
        "list_uneven",
        json!({ "base": base(), "design": "list", "factors": [
            { "pointer": "/pairs/soft-board/friction", "values": [0.2, 0.3] },
            { "pointer": "/pairs/soft-soft/restitution", "values": [0.5] }
        ]}),
    )
    .unwrap_err();
    assert!(
        err.contains("factors[1]") && err.contains("1 values"),
        "{err}"
    );
}

#[test]
fn samples_are_seeded_within_the_range_and_crossed_with_the_levels() {
    let sweep = |design: Value| {
        json!({ "base": base(), "design": design, "factors": [
            { "name": "side", "pointer": "/rods/0/position/1", "values": [-0.01, 0.01] },
            { "name": "mu", "pointer": "/pairs/*/friction", "range": [0.2, 0.4] },
            { "name": "e", "pointer": "/pairs/*/restitution", "range": [0.4, 0.8] }
        ]})
    };
    for (name, design) in [
        ("lhs", json!({ "lhs": { "points": 5, "seed": 3 } })),
        ("sobol", json!({ "sobol": { "points": 5, "seed": 3 } })),
    ] {
        let a = expand(name, sweep(design.clone())).unwrap();
        let b = expand(name, sweep(design)).unwrap();
        assert_eq!(a.variants.len(), 10, "{name}");
        let mu: Vec<f64> = column(&a, "mu")
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert!(mu.iter().all(|m| (0.2..0.4).contains(m)), "{name}: {mu:?}");
        // The same points for each level of `side`.
        assert_eq!(mu[..5], mu[5..], "{name}");
        let scenes = |p: &Plan| {
            p.variants
                .iter()
                .map(|v| v.scene.to_string())
                .collect::<Vec<_>>()
        };
        assert_eq!(scenes(&a), scenes(&b), "{name}: not deterministic");
        assert_eq!(a.groups, ["side", "sample"]);
    }
    // Latin hypercube: each fifth of the range holds one point.
    let plan = expand(
        "lhs_strata",
        sweep(json!({ "lhs": { "points": 5, "seed": 3 } })),
    )
    .unwrap();
    let mut strata: Vec<usize> = column(&plan, "e")[..5]
        .iter()
        .map(|v| ((v.as_f64().unwrap() - 0.4) / 0.4 * 5.0) as usize)
        .collect();
    strata.sort();
    assert_eq!(strata, [0, 1, 2, 3, 4]);
}

#[test]
fn repetitions_perturb_the_same_way_for_every_variant() {
    let plan = expand(
        "reps",
        json!({ "base": base(),
            "factors": [{ "name": "mu", "pointer": "/pairs/soft-board/friction", "values": [0.2, 0.3] }],
            "repetitions": { "count": 3, "seed": 40, "perturb": [{ "pointer": "/rods/0/position/0", "uniform": 1e-3 }] }
        }),
    )
    .unwrap();
    assert_eq!(plan.variants.len(), 6);
    assert_eq!(plan.columns, ["mu", "rep", "seed"]);
    let x: Vec<f64> = plan
        .variants
        .iter()
        .map(|v| v.scene["rods"][0]["position"][0].as_f64().unwrap())
        .collect();
    assert!(
        x.iter().all(|x| (x - 0.02).abs() <= 1e-3 && *x != 0.02),
        "{x:?}"
    );
    assert_eq!(
        x[..3],
        x[3..],
        "repetition r draws the same for every variant"
    );
    assert_ne!(x[0], x[1]);
    assert_eq!(column(&plan, "seed")[2], &json!(42));
    let err = expand(
        "reps_none",
        json!({ "base": base(), "repetitions": { "count": 2 } }),
    )
    .unwrap_err();
    assert!(
        err.contains("repetitions.perturb") && err.contains("deterministic"),
        "{err}"
    );
}

#[test]
fn scenes_factor_and_set_build_the_paper_sweep() {
    let plan = load_plan(&root().join("sweeps/chute_paper.json")).unwrap();
    assert_eq!(plan.variants.len(), 48);
    assert_eq!(plan.groups, ["arrangement", "material", "sample"]);
    let acrylic_c = plan
        .variants
        .iter()
        .find(|v| v.params[0] == json!("C") && v.params[1] == json!("acrylic"))
        .unwrap();
    assert_eq!(acrylic_c.scene["defaults"]["material"], json!("acrylic"));
    assert_eq!(acrylic_c.scene["materials"]["acrylic"], json!("acrylic"));
    assert_eq!(acrylic_c.scene["duration"], json!(0.5));
    // Arrangement C's rod 1 starts rolling: the scene is chute_brass_c's.
    assert_eq!(acrylic_c.scene["rods"][1]["velocity"], json!([0.3, 0, 0]));
    let mu = acrylic_c.params[2].as_f64().unwrap();
    assert_eq!(
        acrylic_c.scene["pairs"]["default"]["friction"].as_f64(),
        Some(mu)
    );
}

#[test]
fn perturbations_and_sets_are_named_when_refused() {
    let err = expand(
        "perturb_string",
        json!({ "base": base(), "repetitions": { "count": 2, "perturb": [{ "pointer": "/name", "normal": 0.1 }] } }),
    )
    .unwrap_err();
    assert!(
        err.contains("repetitions.perturb[0].pointer") && err.contains("not a number"),
        "{err}"
    );
    let err = expand(
        "set_unknown",
        json!({ "base": base(), "set": [{ "pointer": "/rods/0/colour", "value": "red" }] }),
    )
    .unwrap_err();
    assert!(
        err.contains("set[0].value") && err.contains("unknown field `colour`"),
        "{err}"
    );
    let err = expand(
        "overlap",
        json!({ "base": base(), "factors": [{ "pointer": "/rods/0/position/0", "values": [0.1] }] }),
    )
    .unwrap_err();
    assert!(
        err.contains("v0000") && err.contains("interpenetrate"),
        "{err}"
    );
    let err = expand(
        "sobol_seed",
        json!({ "base": base(), "design": { "sobol": { "points": 4, "seed": -1 } },
        "factors": [{ "pointer": "/duration", "range": [0.1, 0.2] }] }),
    )
    .unwrap_err();
    assert!(err.contains("design.sobol.seed = -1"), "{err}");
    // a metric of a column the runs never write: refused before anything runs (it used to
    // run every variant and leave every metric cell blank)
    let err = expand(
        "metric_column",
        json!({ "base": base(), "metrics": [{ "name": "x", "rod": 0, "column": "xx_m", "at": 0.01 }] }),
    )
    .unwrap_err();
    assert!(
        err.contains("metrics[0].column = \"xx_m\"") && err.contains("x_m, y_m"),
        "{err}"
    );
    let good = json!({ "base": base(), "metrics": [{ "name": "x", "rod": 0, "column": "x_m", "at": 0.01 }] });
    assert!(expand("metric_column_good", good).is_ok());
    // a variant whose run its own step cap would refuse: refused now, not at run time
    let err = expand(
        "step_cap",
        json!({ "base": base(), "set": [{ "pointer": "/guards", "value": { "max_steps": 10 } }] }),
    )
    .unwrap_err();
    assert!(
        err.contains("v0000") && err.contains("more than the cap of 1.000e1"),
        "{err}"
    );
}

/// Plans that could only exhaust the memory are refused, naming the count, before any
/// variant is made: a sample of 1e8 points, 1e10 repetitions, and a grid whose three lists
/// of 100 values cross into 1e6 runs (each list alone is fine).
#[test]
fn plans_beyond_the_run_limit_are_refused() {
    let hundred: Vec<f64> = (0..100).map(|i| 0.1 + 0.001 * f64::from(i)).collect();
    for (name, sweep, needles) in [
        (
            "lhs",
            json!({ "base": base(), "factors": [
                { "name": "mu", "pointer": "/pairs/*/friction", "range": [0.1, 0.5] } ],
                "design": { "lhs": { "points": 100_000_000, "seed": 1 } } }),
            vec!["design.lhs.points = 100000000", "from 1 to 100000"],
        ),
        (
            "reps",
            json!({ "base": base(), "factors": [
                { "name": "mu", "pointer": "/pairs/*/friction", "values": [0.2] } ],
                "repetitions": { "count": 10_000_000_000i64, "seed": 1,
                                 "perturb": [ { "pointer": "/rods/0/position/0", "uniform": 1e-6 } ] } }),
            vec!["repetitions.count = 10000000000", "from 1 to 100000"],
        ),
        (
            "grid",
            json!({ "base": base(), "factors": [
                { "name": "a", "pointer": "/pairs/*/friction", "values": hundred },
                { "name": "b", "pointer": "/pairs/*/restitution", "values": hundred },
                { "name": "c", "pointer": "/duration", "values": hundred } ] }),
            vec!["design", "plans 1000000 runs", "at most 100000"],
        ),
    ] {
        let e = expand(name, sweep).unwrap_err();
        for n in needles {
            assert!(e.contains(n), "{name}: {n:?} not in {e}");
        }
    }
    // the same three lists zipped are 100 runs, not a million
    let zipped = expand(
        "zipped",
        json!({ "base": base(), "design": "list", "factors": [
            { "name": "a", "pointer": "/pairs/*/friction", "values": hundred },
            { "name": "b", "pointer": "/pairs/*/restitution", "values": hundred },
            { "name": "c", "pointer": "/duration", "values": hundred } ] }),
    )
    .unwrap();
    assert_eq!(zipped.variants.len(), 100);
}

/// A base scene that gives a material twice is refused as the scene itself refuses it: the
/// sweep reads its text, not only the value (which keeps the last of the two in silence).
#[test]
fn a_base_scene_with_a_key_given_twice_is_refused() {
    let text = std::fs::read_to_string(base()).unwrap().replacen(
        "\"soft\": { \"young_modulus\": 2e6, \"poisson_ratio\": 0.3, \"density\": 1000 },",
        "\"soft\": { \"young_modulus\": 2e6, \"poisson_ratio\": 0.3, \"density\": 1000 },\n    \"soft\": \"brass\",",
        1,
    );
    assert!(
        text.contains("\"soft\": \"brass\""),
        "the replacement found its text"
    );
    let file =
        std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("rapier-rods-plan-twice-base.json");
    std::fs::write(&file, text).unwrap();
    let e = expand(
        "twice",
        json!({ "base": file, "factors": [
            { "name": "mu", "pointer": "/pairs/*/friction", "values": [0.2] } ] }),
    )
    .unwrap_err();
    assert!(
        e.contains("not a scene") && e.contains("\"soft\" is given twice"),
        "{e}"
    );
}
