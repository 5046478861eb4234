//! The core API's bad arguments get errors that name the function, the argument and its
//! value, never a panic, a hang or a silent nothing: a duration to advance by, a material id
//! of another set (looked up: `None`), a rod handle of another world, the kind of rod a run expects.

mod common;
use common::*;
use rapier_rods::prelude::*;

#[test]
fn advance_refuses_a_duration_it_cannot_take_and_counts_the_steps_of_one_it_can() {
    let (mut w, _, brass, _) = world(0.3, 0.6);
    w.insert_rod(RodBuilder::new(R, L, brass)).unwrap();
    let dt = 1e-6;
    w.set_time_step(dt).unwrap();
    for bad in [f64::NAN, -1.0, -dt, f64::INFINITY] {
        let e = w.advance(bad).unwrap_err().to_string();
        assert!(e.starts_with("RodWorld::advance(duration) = "), "{e}");
        assert!(e.contains("must be a finite number >= 0"), "{e}");
    }
    assert_eq!(
        (w.steps(), w.time()),
        (0, 0.0),
        "a refused duration took a step"
    );
    assert_eq!(w.advance(0.0).unwrap(), 0);
    assert_eq!(w.advance(3.0 * dt).unwrap(), 3);
    assert_eq!(w.steps(), 3);
}

#[test]
fn ids_and_handles_of_another_set_or_world_are_named_not_followed() {
    // a pair of materials the set does not have (ids of the paper's set, on an empty set)
    let paper = MaterialSet::paper();
    let brass = paper.id("brass").unwrap();
    let mut empty = MaterialSet::new();
    let e = empty
        .set_pair(brass, brass, PairProperties::new(0.3, 0.6))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("MaterialSet::set_pair(a) = 1") && e.contains("not a material of this set"),
        "{e}"
    );
    // looking up an id of another set: nothing, rather than a panic or the default pair
    let (acrylic, abs) = (paper.id("acrylic").unwrap(), paper.id("abs").unwrap());
    let mut two = MaterialSet::new();
    let only = two.insert("acrylic", Material::ACRYLIC).unwrap();
    assert_eq!(two.get(only), Some(&Material::ACRYLIC));
    assert_eq!(two.name(only), Some("acrylic"));
    assert!(two.get(abs).is_none() && two.name(abs).is_none());
    assert!(two.pair(only, abs).is_none() && two.pair(abs, only).is_none());
    assert_eq!(two.pair(only, acrylic), Some(two.default_pair()));
    assert_eq!(paper[abs], Material::ABS);
    let indexed = std::panic::catch_unwind(|| two[abs]).unwrap_err();
    let message = indexed.downcast_ref::<String>().unwrap();
    assert_eq!(
        message, "MaterialId(2) is not a material of this set (it has 1)",
        "{message}"
    );
    // a rod of another world
    let (mut one, _, brass, _) = world(0.3, 0.6);
    let (mut two, ..) = world(0.3, 0.6);
    two.insert_rod(RodBuilder::new(R, L, brass)).unwrap();
    let theirs = two
        .insert_rod(RodBuilder::new(R, L, brass).translation(Vector::new(0.0, 0.0, 1.0)))
        .unwrap();
    let mine = one.insert_rod(RodBuilder::new(R, L, brass)).unwrap();
    assert!(one.get_rod_body(theirs).is_none());
    assert!(one.get_rod_body(mine).is_some());
    // a handle of the right index but another body (a wall's), and a removed rod's
    let wall = one
        .insert_wall(WallBuilder::plane(Vector::ZERO, Vector::Z, brass))
        .unwrap();
    let forged = RodHandle {
        body: wall.body.unwrap(),
        ..mine
    };
    assert!(one.get_rod_body(forged).is_none());
    one.remove_rod(mine).unwrap();
    assert!(one.get_rod_body(mine).is_none());
}

#[test]
fn an_expected_kind_of_rod_must_be_a_rod_of_this_world() {
    let (mut w, _, brass, _) = world(0.3, 0.6);
    let shape = |radius: f64, length: f64| RodShape { radius, length };
    for (bad, needle) in [
        (
            shape(-1.0, L),
            "DemPipeline::expect_rods(shape).radius = -1",
        ),
        (
            shape(R, f64::NAN),
            "DemPipeline::expect_rods(shape).length = NaN",
        ),
    ] {
        let e = w.expect_rods(bad, brass).unwrap_err().to_string();
        assert!(e.starts_with(needle), "{e}");
    }
    let foreign = MaterialId(w.dem.materials().len());
    let e = w.expect_rods(shape(R, L), foreign).unwrap_err().to_string();
    assert!(e.contains("is not a material of this pipeline"), "{e}");
    assert!(w.expect_rods(shape(R, L), brass).is_ok());
}

#[test]
fn a_scene_with_nothing_to_touch_has_an_infinite_step_that_configure_explains() {
    let mut dem = DemPipeline::new(MaterialSet::paper());
    let brass = dem.materials().id("brass").unwrap();
    let (mut bodies, mut colliders) = (RigidBodySet::new(), ColliderSet::new());
    dem.insert_rod(RodBuilder::new(R, L, brass), &mut bodies, &mut colliders)
        .unwrap();
    let report = dem.time_step_report();
    assert_eq!(report.time_step, f64::INFINITY, "one rod and no wall");
    let mut params = IntegrationParameters::default();
    let e = dem
        .configure(&mut params, report.time_step)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("DemPipeline::configure(dt) = inf"), "{e}");
    assert!(e.contains("expect_rods"), "{e}");
    // a second rod can touch the first: a finite step
    dem.insert_rod(
        RodBuilder::new(R, L, brass).translation(Vector::new(0.0, 0.0, 1.0)),
        &mut bodies,
        &mut colliders,
    )
    .unwrap();
    let dt = dem.time_step_report().time_step;
    assert!(dt.is_finite() && dt > 0.0, "{dt}");
    dem.configure(&mut params, dt).unwrap();
}
