//! Insertion and pouring: no overlap (checked by brute force over all pairs, here only),
//! containment, determinism by seed, volume fraction, pouring whatever the call interval,
//! orientation distributions against their closed forms, and errors.

use rapier_rods::app::insert::{InsertError, InsertSpec, Insertion, PourSpec};
use rapier_rods::app::measure::{nematic_order, rod_states, volume_fraction};
use rapier_rods::app::packing::{write_packing, PackedRod};
use rapier_rods::contact::geometry::{closest_axis_parameters, RodAxis};
use rapier_rods::prelude::*;
use std::path::PathBuf;

fn spec(json: &str) -> InsertSpec {
    serde_json::from_str(json).expect("spec parses")
}

fn resolve(json: &str) -> Insertion {
    spec(json)
        .resolve(&MaterialSet::paper(), "insert")
        .expect("valid spec")
}

fn temp(name: &str) -> PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("rapier-rods-insert");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Every pair, brute force: the smallest gap between rod surfaces minus the clearance.
fn worst_gap(rods: &[RodAxis], clearance: f64) -> f64 {
    let mut worst = f64::INFINITY;
    for i in 0..rods.len() {
        for j in i + 1..rods.len() {
            let (a, b) = (&rods[i], &rods[j]);
            let (s, t) = closest_axis_parameters(a, b);
            let gap = (a.point(s) - b.point(t)).length() - a.radius - b.radius;
            worst = worst.min(gap - clearance);
        }
    }
    worst
}

const BOX_SPEC: &str = r#"{
    "region": { "box": { "min": [0, 0, 0], "max": [0.04, 0.03, 0.05] } },
    "count": 3000,
    "rods": { "radius": { "uniform": { "min": 4e-4, "max": 6e-4 } },
              "length": { "choice": { "values": [1e-3, 2e-3, 0], "weights": [2, 1, 1] } },
              "material": { "choice": { "values": ["brass", "abs"], "weights": [3, 1] } } },
    "seed": 11,
    "clearance": 1e-5,
    "avoid": [ { "box": { "center": [0.02, 0.015, 0.025], "half_extents": [0.005, 0.004, 0.02],
                          "rotation": [0.3, 0.2, 0.1] } },
               { "plane": { "point": [0, 0, 0.002], "normal": [0, 0.2, 1] } } ]
}"#;

#[test]
fn no_overlap_inside_the_region_clear_of_obstacles_and_existing_rods() {
    let ins = resolve(BOX_SPEC);
    // rods already there, some poking into the region
    let existing: Vec<RodAxis> = (0..40)
        .map(|i| RodAxis {
            center: Vector::new(0.001 * i as f64, 0.015, 0.045),
            axis: Vector::new(0.0, 1.0, 1.0).normalize(),
            half_length: 0.004,
            radius: 3e-4,
        })
        .collect();
    let rods: Vec<RodAxis> = ins
        .generate(&existing, &[])
        .unwrap()
        .into_iter()
        .map(|r| r.1)
        .collect();
    assert_eq!(rods.len(), 3000);
    for r in &rods {
        assert!(ins.region.contains_rod(r, 1e-5 - 1e-15), "{r:?}");
        for o in &ins.obstacles {
            assert!(o.is_clear(r, 1e-5 - 1e-15), "{r:?} {o:?}");
        }
    }
    let mut all = rods.clone();
    all.extend(existing);
    let gap = worst_gap(&all, 1e-5);
    assert!(gap >= -1e-15, "two rods closer than the clearance by {gap}");
}

#[test]
fn cylinder_region_no_overlap_and_containment() {
    let ins = resolve(
        r#"{ "region": { "cylinder": { "base": [0.01, 0, 0], "axis": [1, 1, 0], "radius": 0.02, "height": 0.05 } },
             "volume_fraction": 0.2,
             "rods": { "radius": 5e-4, "length": 2e-3, "material": "brass",
                       "orientation": { "von_mises_fisher": { "axis": [1, 1, 0], "kappa": 4 } } },
             "seed": 5 }"#,
    );
    let rods: Vec<RodAxis> = ins
        .generate(&[], &[])
        .unwrap()
        .into_iter()
        .map(|r| r.1)
        .collect();
    assert!(rods.len() > 1000, "{}", rods.len());
    for r in &rods {
        assert!(ins.region.contains_rod(r, 0.0), "{r:?}");
    }
    assert!(worst_gap(&rods, 0.0) >= -1e-15);
    // the volume fraction reached, within the stated tolerance
    let v: f64 = rods
        .iter()
        .map(|r| {
            RodShape::new(r.radius, 2.0 * r.half_length)
                .unwrap()
                .volume()
        })
        .sum();
    let phi = v / ins.region.volume();
    assert!(
        (phi - 0.2).abs() <= ins.volume_fraction_tolerance(),
        "{phi}"
    );
    assert!(ins.volume_fraction_tolerance() < 1e-4);
}

fn packed(ins: &Insertion) -> Vec<PackedRod> {
    let m = MaterialSet::paper();
    ins.generate(&[], &[])
        .unwrap()
        .into_iter()
        .map(|(b, a)| PackedRod {
            position: a.center,
            axis: a.axis,
            radius: a.radius,
            length: 2.0 * a.half_length,
            material: m.name(b.material).unwrap().to_string(),
            velocity: b.linvel,
            angular_velocity: b.angvel,
        })
        .collect()
}

#[test]
fn same_seed_same_bytes_other_seed_other_rods() {
    let json = r#"{ "region": { "box": { "min": [0, 0, 0], "max": [0.02, 0.02, 0.02] } }, "count": 500,
        "rods": { "radius": 5e-4, "length": { "uniform": { "min": 0, "max": 2e-3 } }, "material": "brass",
                  "velocity": [0, 0, -1], "velocity_spread": 0.1 }, "seed": SEED }"#;
    let write = |seed: u64, name: &str| {
        let ins = resolve(&json.replace("SEED", &seed.to_string()));
        let path = temp(name);
        write_packing(&path, &packed(&ins), true).unwrap();
        std::fs::read(path).unwrap()
    };
    let (a, b, c) = (write(42, "a.csv"), write(42, "b.csv"), write(43, "c.csv"));
    assert_eq!(a, b);
    assert_ne!(a, c);
    assert_eq!(String::from_utf8(a).unwrap().lines().count(), 501);
}

#[test]
fn rsa_at_low_fraction_matches_the_requested_count_and_measured_fraction() {
    let ins = resolve(
        r#"{ "region": { "box": { "min": [0, 0, 0], "max": [0.03, 0.03, 0.03] } }, "volume_fraction": 0.1,
             "rods": { "radius": 5e-4, "length": 2e-3, "material": "brass" }, "seed": 1 }"#,
    );
    let mut world = RodWorld::new(MaterialSet::paper());
    let handles = ins.insert_into(&mut world).unwrap();
    // independent count: the target volume over one rod's volume, rounded to nearest
    let one = RodShape::new(5e-4, 2e-3).unwrap().volume();
    let expected = (0.1 * 0.03f64.powi(3) / one).round() as usize;
    assert!(
        handles.len().abs_diff(expected) <= 1,
        "{} vs {expected}",
        handles.len()
    );
    // the measured fraction (exact volume inside) agrees: every rod is wholly inside
    let (phi, _) = volume_fraction(&rod_states(&world), &ins.region);
    assert!(
        (phi - 0.1).abs() <= ins.volume_fraction_tolerance() + 1e-12,
        "{phi}"
    );
}

#[test]
fn jammed_and_misfit_insertions_say_how_far_they_got() {
    let ins = resolve(
        r#"{ "region": { "box": { "min": [0, 0, 0], "max": [0.01, 0.01, 0.01] } }, "count": 100000,
             "rods": { "radius": 1e-3, "length": 0, "material": "brass" }, "max_attempts": 300 }"#,
    );
    match ins.generate(&[], &[]) {
        Err(
            e @ InsertError::Jammed {
                placed,
                volume_fraction,
                attempts,
                ..
            },
        ) => {
            assert!(placed > 50 && placed < 200, "{placed}");
            assert!(
                volume_fraction > 0.2 && volume_fraction < 0.5,
                "{volume_fraction}"
            );
            assert_eq!(attempts, 300);
            let msg = e.to_string();
            assert!(
                msg.contains(&format!("placed {placed} of 100000 rods")),
                "{msg}"
            );
        }
        other => panic!("{other:?}"),
    }
    let ins = resolve(
        r#"{ "region": { "box": { "min": [0, 0, 0], "max": [0.01, 0.01, 0.01] } }, "count": 1,
             "rods": { "radius": 1e-3, "length": 0.05, "material": "brass" }, "max_attempts": 50 }"#,
    );
    let e = ins.generate(&[], &[]).unwrap_err();
    assert!(matches!(e, InsertError::DoesNotFit { index: 0, .. }), "{e}");
}

#[test]
fn bad_specs_are_named() {
    let m = MaterialSet::paper();
    let err = |json: &str| spec(json).resolve(&m, "insert[0]").unwrap_err().to_string();
    let base = r#"{ "region": { "box": { "min": [0, 0, 0], "max": [1, 1, 1] } }, "count": 1,
                    "rods": { "radius": R, "length": 0, "material": "M" } }"#;
    let e = err(&base.replace('R', "-1").replace('M', "brass"));
    assert!(e.starts_with("insert[0].rods.radius = -1"), "{e}");
    let e = err(&base.replace('R', "1e-3").replace('M', "steel"));
    assert!(
        e.contains("insert[0].rods.material = \"steel\"") && e.contains("brass"),
        "{e}"
    );
    let e = err(&base
        .replace('R', r#"{ "uniform": { "min": 2e-3, "max": 1e-3 } }"#)
        .replace('M', "brass"));
    assert!(e.starts_with("insert[0].rods.radius.uniform.max"), "{e}");
    let e = err(
        r#"{ "region": { "box": { "min": [0, 0, 0], "max": [1, 1, 1] } }, "count": 1, "volume_fraction": 0.1,
                     "rods": { "radius": 1e-3, "length": 0, "material": "brass" } }"#,
    );
    assert!(
        e.contains("exactly one of count and volume_fraction"),
        "{e}"
    );
    let bad: Result<InsertSpec, _> = serde_json::from_str(
        r#"{ "region": { "box": { "min": [0, 0, 0], "max": [1, 1, 1] } }, "count": 1, "colour": 2,
             "rods": { "radius": 1e-3, "length": 0, "material": "brass" } }"#,
    );
    assert!(bad.unwrap_err().to_string().contains("colour"));
    // amounts that place nothing, or that could only hang or exhaust the memory
    let sized = |count: &str, attempts: &str| {
        err(&format!(
            r#"{{ "region": {{ "box": {{ "min": [0, 0, 0], "max": [1, 1, 1] }} }}, "count": {count},
                 "max_attempts": {attempts}, "rods": {{ "radius": 1e-3, "length": 0, "material": "brass" }} }}"#
        ))
    };
    let e = sized("0", "10");
    assert!(
        e.starts_with("insert[0].count = 0") && e.contains("at least 1"),
        "{e}"
    );
    let e = sized("20000000", "10");
    assert!(
        e.starts_with("insert[0].count = 20000000") && e.contains("at most 10000000"),
        "{e}"
    );
    // a fraction of a cubic metre in 0.1 mm spheres: some 1e11 rods
    let e = err(
        r#"{ "region": { "box": { "min": [0, 0, 0], "max": [1, 1, 1] } }, "volume_fraction": 0.5,
             "rods": { "radius": 1e-4, "length": 0, "material": "brass" } }"#,
    );
    assert!(
        e.starts_with("insert[0].volume_fraction = 0.5") && e.contains("1.194e11 rods"),
        "{e}"
    );
    let e = sized("10", "1000000000000");
    assert!(
        e.starts_with("insert[0].max_attempts = 1000000000000") && e.contains("1 to 1000000"),
        "{e}"
    );
    let pour: PourSpec = serde_json::from_str(
        r#"{ "region": { "box": { "min": [0, 0, 0], "max": [1, 1, 1] } }, "rate": 1e11, "end": 0.001,
             "rods": { "radius": 1e-3, "length": 0, "material": "brass" } }"#,
    )
    .unwrap();
    let e = pour.resolve(&m, "pour[0]").unwrap_err().to_string();
    assert!(
        e.starts_with("pour[0].rate = 100000000000") && e.contains("pours 100000000 rods"),
        "{e}"
    );
    // a count past the counter's range is refused before it is counted
    let pour = PourSpec {
        rate: 1e20,
        end: 1.0,
        ..pour
    };
    let e = pour.resolve(&m, "pour[0]").unwrap_err().to_string();
    assert!(e.starts_with("pour[0].rate = 100000000000000000000"), "{e}");
}

#[test]
fn orientation_distributions_match_their_order_parameters() {
    let region = r#"{ "box": { "min": [0, 0, 0], "max": [1, 1, 1] } }"#;
    let s2_of = |orientation: &str| {
        let ins = resolve(&format!(
            r#"{{ "region": {region}, "count": 4000, "rods": {{ "radius": 1e-3, "length": 2e-3,
                 "material": "brass", "orientation": {orientation} }}, "seed": 9 }}"#
        ));
        let mut world = RodWorld::new(MaterialSet::paper());
        ins.insert_into(&mut world).unwrap();
        nematic_order(&rod_states(&world), &ins.region).unwrap()
    };
    let n = 4000f64;
    // isotropic: 0 within the sampling error (the std of a diagonal element of Q is
    // 1/sqrt(5N); the largest eigenvalue of the noise is a few of them)
    let iso = s2_of("\"isotropic\"");
    assert!(iso.s2 > 0.0 && iso.s2 < 3.0 / n.sqrt(), "{}", iso.s2);
    // uniform cone of half angle a: <P2> = (c + c²)/2 with c = cos a
    let c = 40f64.to_radians().cos();
    let cone = s2_of(r#"{ "cone": { "axis": [0, 1, 1], "max_angle_deg": 40 } }"#);
    assert!(
        (cone.s2 - 0.5 * (c + c * c)).abs() < 4.0 / n.sqrt(),
        "{}",
        cone.s2
    );
    assert!(
        cone.director
            .dot(Vector::new(0.0, 1.0, 1.0).normalize())
            .abs()
            > 0.99
    );
    // von Mises-Fisher: <P2> = 1 - 3 coth(k)/k + 3/k²
    let k = 5.0f64;
    let vmf = s2_of(r#"{ "von_mises_fisher": { "axis": [1, 0, 0], "kappa": 5 } }"#);
    let expected = 1.0 - 3.0 / (k.tanh() * k) + 3.0 / (k * k);
    assert!(
        (vmf.s2 - expected).abs() < 4.0 / n.sqrt(),
        "{} vs {expected}",
        vmf.s2
    );
}

fn pour_world() -> RodWorld {
    let mut world = RodWorld::new(MaterialSet::paper());
    let brass = world.dem.materials().id("brass").unwrap();
    // a rod already in the pour region
    world
        .insert_rod(RodBuilder::new(1e-3, 0.01, brass).translation(Vector::new(0.01, 0.01, 0.01)))
        .unwrap();
    world
}

#[test]
fn pouring_gives_the_same_rods_whatever_the_call_interval() {
    let spec: PourSpec = serde_json::from_str(
        r#"{ "region": { "box": { "min": [0, 0, 0], "max": [0.02, 0.02, 0.02] } }, "rate": 2000, "start": 0.001, "end": 0.1,
             "rods": { "radius": 5e-4, "length": 1.5e-3, "material": { "choice": { "values": ["brass", "abs"] } },
                       "velocity": [0, 0, -0.3], "velocity_spread": 0.05 }, "seed": 77 }"#,
    )
    .unwrap();
    let run = |interval: f64| {
        let mut world = pour_world();
        let mut pour = spec.resolve(world.dem.materials(), "pour").unwrap();
        let mut t = 0.0;
        while !pour.is_done() {
            t += interval;
            let report = pour.pour_at(t, &mut world).unwrap();
            assert_eq!(report.waiting, 0);
        }
        assert_eq!(pour.total(), 198);
        rapier_rods::app::packing::packing_from_world(&world)
    };
    let a = run(0.0005);
    let b = run(0.0137);
    let c = run(1.0);
    assert_eq!(a.len(), 199);
    assert_eq!(a, b);
    assert_eq!(a, c);
    // clear of each other and of the rod that was there
    let axes: Vec<RodAxis> = a
        .iter()
        .map(|r| RodAxis {
            center: r.position,
            axis: r.axis,
            half_length: 0.5 * r.length,
            radius: r.radius,
        })
        .collect();
    assert!(worst_gap(&axes, 0.0) >= -1e-12);
}

#[test]
fn pour_due_times_follow_the_rate() {
    let spec: PourSpec = serde_json::from_str(
        r#"{ "region": { "box": { "min": [0, 0, 0], "max": [0.1, 0.1, 0.1] } }, "rate": 100, "end": 0.5,
             "rods": { "radius": 1e-3, "length": 0, "material": "brass" } }"#,
    )
    .unwrap();
    let mut world = RodWorld::new(MaterialSet::paper());
    let mut pour = spec.resolve(world.dem.materials(), "pour").unwrap();
    assert_eq!(pour.total(), 50);
    assert_eq!(pour.pour_at(0.0, &mut world).unwrap().inserted, 1);
    assert_eq!(pour.pour_at(0.0999, &mut world).unwrap().inserted, 9);
    assert_eq!(pour.pour_at(0.1, &mut world).unwrap().inserted, 1);
    assert_eq!(pour.pour_at(10.0, &mut world).unwrap().total, 50);
    assert_eq!(world.dem.rod_count(), 50);
}

/// The rods due by a time, against their definition: every k of the pour whose due time
/// `start + k / rate` is at or before it, counted one by one; at rates and starts that do not
/// divide evenly, and at times on, just before and just after the due times.
#[test]
fn rods_due_by_a_time_are_those_whose_due_time_has_come() {
    for (rate, start, end) in [
        (100.0, 0.0, 0.5),
        (1.0 / 3.0, -2.0, 40.0),
        (7.3, 0.1, 3.0),
        (7.3, 1e6, 1e6 + 3.0),
    ] {
        let spec: PourSpec = serde_json::from_value(serde_json::json!({
            "region": { "box": { "min": [0, 0, 0], "max": [0.1, 0.1, 0.1] } },
            "rate": rate, "start": start, "end": end,
            "rods": { "radius": 1e-3, "length": 0, "material": "brass" } }))
        .unwrap();
        let world = RodWorld::new(MaterialSet::paper());
        let pour = spec.resolve(world.dem.materials(), "pour").unwrap();
        let counted = |t: f64| (0..pour.total()).filter(|&k| pour.due_time(k) <= t).count() as u64;
        let mut times = vec![start - 1.0, end + 1.0];
        for k in 0..pour.total() {
            let t = pour.due_time(k);
            times.extend([t, t.next_down(), t.next_up()]);
        }
        for &t in &times {
            assert_eq!(
                pour.due_by(t),
                counted(t),
                "rate {rate}, start {start}, t = {t}"
            );
        }
        // once rods are poured, none fewer are due than were poured
        let expected: Vec<u64> = times.iter().map(|&t| counted(t)).collect();
        let mut world = RodWorld::new(MaterialSet::paper());
        let mut pour = pour;
        pour.pour_at(pour.due_time(pour.total() / 2), &mut world)
            .unwrap();
        assert!(pour.poured() > 0);
        for (&t, &n) in times.iter().zip(&expected) {
            assert_eq!(pour.due_by(t), n.max(pour.poured()), "t = {t}");
        }
    }
}

/// Rods inserted into a conical hopper's mesh keep clear of its triangles: after one force
/// evaluation the DEM's own rod-wall geometry (independent of the parry distance the
/// insertion uses) finds no wall contact, while a looser clearance test of the same rods,
/// moved down by more than the clearance, finds some (so the check can see a contact).
#[test]
fn insertion_keeps_clear_of_a_mesh_wall() {
    use rapier_rods::wall::shapes;
    let mut world = RodWorld::new(MaterialSet::paper());
    let abs = world.dem.materials().id("abs").unwrap();
    let hopper = shapes::conical_hopper(0.06, 0.02, 0.04, 32).unwrap();
    world
        .insert_wall(WallBuilder::mesh(hopper, abs).unwrap())
        .unwrap();
    let ins = resolve(
        r#"{ "region": { "cylinder": { "base": [0, 0, 0.01], "axis": [0, 0, 1],
                                       "radius": 0.03, "height": 0.04 } },
             "count": 150,
             "rods": { "radius": 1e-3, "length": 6e-3, "material": "brass" },
             "seed": 5, "clearance": 1e-4 }"#,
    );
    let handles = ins.insert_into(&mut world).unwrap();
    assert_eq!(handles.len(), 150);
    let wall_contacts = |world: &mut RodWorld| {
        let p = &mut world.physics;
        world.dem.apply_forces(
            &p.integration_parameters,
            &mut p.bodies,
            &mut p.colliders,
            &p.narrow_phase,
        );
        world
            .contacts()
            .iter()
            .filter(|c| matches!(c.other, ContactOther::Wall(..)))
            .count()
    };
    assert_eq!(wall_contacts(&mut world), 0);
    // push every rod outwards by 1.5 mm: many now touch the cone
    for h in &handles {
        let body = &mut world.physics.bodies[h.body];
        let c = body.translation();
        let out = Vector::new(c.x, c.y, 0.0).normalize_or_zero() * 1.5e-3;
        body.set_translation(c + out, true);
    }
    let touching = wall_contacts(&mut world);
    println!("after pushing out: {touching} wall contacts");
    assert!(touching > 10, "{touching}");
}

/// A pour that falls behind says so when the run ends: 1000 rods due within 1 ms into a box
/// that holds a few dozen (they fall 0.5 mm in that time) leave a warning with the count; the
/// same pour at a rate its box can take leaves none.
#[test]
fn a_pour_that_finds_no_room_says_so_at_the_end() {
    use rapier_rods::app::run::{run_scene, RunOptions};
    use rapier_rods::app::scene::Scene;
    let scene = |rate: f64| {
        Scene::from_json(&format!(
            r#"{{ "materials": {{ "brass": "brass", "abs": "abs" }},
                 "walls": [ {{ "point": [0, 0, 0], "normal": [0, 0, 1], "material": "abs" }} ],
                 "pour": [ {{ "region": {{ "box": {{ "min": [0, 0, 0.002], "max": [0.006, 0.006, 0.006] }} }},
                             "rate": {rate}, "end": 0.001,
                             "rods": {{ "radius": 1e-3, "length": 0, "material": "brass" }} }} ],
                 "young_modulus_scale": 0.001, "time_step": "auto", "duration": 0.0015 }}"#
        ))
        .unwrap()
    };
    let options = RunOptions {
        progress: false,
        handle_signals: false,
        ..RunOptions::default()
    };
    let short = run_scene(&scene(1e6), &options).unwrap();
    let said: Vec<_> = short
        .summary
        .warnings
        .iter()
        .filter(|w| w.starts_with("pour[0]: ") && w.contains("poured (of its 1000)"))
        .collect();
    assert_eq!(said.len(), 1, "{:?}", short.summary.warnings);
    let whole = run_scene(&scene(4000.0), &options).unwrap();
    assert!(
        whole
            .summary
            .warnings
            .iter()
            .all(|w| !w.contains("rods poured")),
        "{:?}",
        whole.summary.warnings
    );
}
