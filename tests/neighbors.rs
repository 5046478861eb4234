//! The neighbour list misses no contact: every step, every pair of rods whose axis segments
//! are closer than r1 + r2, and every rod penetrating a wall, found by a brute-force search
//! over all pairs (here, in the test only), is among the contacts the pipeline computed; and
//! every contact it computed touches. On a gas (fast rods, many rebuilds), a pour (rods falling
//! into a box and piling up) and a bed (rods at rest, side by side). And the list changes
//! nothing but the rebuilds: runs with different skins are the same to the last bit.

mod common;
use common::*;
use rapier_rods::contact::geometry::{closest_axis_parameters, RodAxis};
use rapier_rods::prelude::*;
use rapier_rods::wall::WallMotion;
use std::collections::BTreeSet;

const RAD: f64 = 1e-3;
const LEN: f64 = 6e-3;

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn vector(&mut self) -> Vector {
        Vector::new(self.next() - 0.5, self.next() - 0.5, self.next() - 0.5) * 2.0
    }
}

/// A box of side `side` (m) with its floor at z = 0, rods on a grid inside, random axes and
/// velocities up to `speed`, starting `lift` above the floor. The material is soft (E = 10 MPa)
/// so that the step is long and a pour takes few steps: the list does not care.
fn scene(n: usize, side: f64, speed: f64, gravity: bool, lift: f64) -> RodWorld {
    let mut materials = MaterialSet::new();
    let soft = insert_soft(&mut materials);
    materials
        .set_default_pair(PairProperties::new(0.3, 0.5))
        .unwrap();
    let (acrylic, abs) = (soft, soft);
    let mut w = RodWorld::new(materials);
    w.set_gravity(Vector::ZERO).unwrap();
    if gravity {
        w.set_gravity(Vector::new(0.0, 0.0, -9.81)).unwrap();
    }
    for (p, nrm) in [
        (Vector::ZERO, Vector::Z),
        (Vector::new(0.0, 0.0, side + lift), -Vector::Z),
        (Vector::new(-0.5 * side, 0.0, 0.0), Vector::X),
        (Vector::new(0.5 * side, 0.0, 0.0), -Vector::X),
        (Vector::new(0.0, -0.5 * side, 0.0), Vector::Y),
        (Vector::new(0.0, 0.5 * side, 0.0), -Vector::Y),
    ] {
        w.insert_wall(WallBuilder::plane(p, nrm, abs)).unwrap();
    }
    let cell = LEN + 2.0 * RAD + 1e-4;
    let per = (side / cell).floor() as usize;
    assert!(n <= per * per * per, "{n} rods do not fit the box");
    let mut rng = Rng(0x2545_F491_4F6C_DD1D);
    for i in 0..n {
        let (ix, iy, iz) = (i % per, (i / per) % per, i / (per * per));
        let c = Vector::new(
            (ix as f64 + 0.5) * cell - 0.5 * side,
            (iy as f64 + 0.5) * cell - 0.5 * side,
            (iz as f64 + 0.5) * cell + lift,
        );
        w.insert_rod(
            RodBuilder::new(RAD, LEN, acrylic)
                .translation(c)
                .axis(rng.vector())
                .linvel(rng.vector() * speed),
        )
        .unwrap();
    }
    w.use_auto_time_step().unwrap();
    w
}

/// Touching pairs by brute force: (i, j) rod pairs, (i, wall) rod-wall pairs.
fn brute_force(w: &RodWorld) -> BTreeSet<(u32, i64)> {
    let axes: Vec<RodAxis> = w
        .dem
        .rods()
        .map(|(h, shape, _)| {
            let rb = w.rod_body(h);
            RodAxis {
                center: rb.translation(),
                axis: *rb.rotation() * Vector::Z,
                half_length: 0.5 * shape.length,
                radius: shape.radius,
            }
        })
        .collect();
    let mut touching = BTreeSet::new();
    for i in 0..axes.len() {
        for j in i + 1..axes.len() {
            let (a, b) = (&axes[i], &axes[j]);
            let (s, t) = closest_axis_parameters(a, b);
            if (a.point(s) - b.point(t)).length() < a.radius + b.radius {
                touching.insert((i as u32, j as i64));
            }
        }
        for (k, (wall, _)) in w.dem.walls().enumerate() {
            let pose = w.physics.colliders[wall.collider].position();
            let n = pose.rotation * Vector::Z;
            let a = &axes[i];
            let lowest = (a.center - pose.translation).dot(n) - a.half_length * a.axis.dot(n).abs();
            if lowest < a.radius {
                touching.insert((i as u32, -(k as i64) - 1));
            }
        }
    }
    touching
}

fn recorded(w: &RodWorld) -> BTreeSet<(u32, i64)> {
    w.contacts()
        .iter()
        .map(|c| match c.other {
            ContactOther::Rod(j) => (c.rod1, j as i64),
            ContactOther::Wall(k, _) => (c.rod1, -(k as i64) - 1),
        })
        .collect()
}

/// Steps `steps` times comparing the contacts with the brute force; returns the list builds
/// and the largest number of touching pairs seen.
fn check(mut w: RodWorld, steps: usize) -> (u64, usize) {
    let mut most = 0;
    for step in 0..steps {
        // the contacts of a step are computed from the poses it starts from
        let expected = brute_force(&w);
        w.step();
        let got = recorded(&w);
        let missed: Vec<_> = expected.difference(&got).collect();
        let extra: Vec<_> = got.difference(&expected).collect();
        assert!(
            missed.is_empty() && extra.is_empty(),
            "step {step}: missed {missed:?}, not touching {extra:?}"
        );
        most = most.max(expected.len());
    }
    (w.dem.list_builds(), most)
}

#[test]
fn a_gas_misses_no_contact() {
    // 200 rods at up to 2 m/s in a 50 mm box: the list is rebuilt often
    let (builds, most) = check(scene(200, 0.05, 2.0, false, 0.0), 3000);
    println!("gas: {builds} list builds, up to {most} contacts");
    assert!(builds > 10 && most > 5, "{builds} builds, {most} contacts");
}

#[test]
fn a_pour_misses_no_contact() {
    // 100 rods dropped from 1 mm above a 50 mm box's floor pile up on it (0.11 s)
    let (builds, most) = check(scene(100, 0.05, 0.3, true, 0.001), 80_000);
    println!("pour: {builds} list builds, up to {most} contacts");
    assert!(builds > 5 && most > 20, "{builds} builds, {most} contacts");
}

#[test]
fn a_bed_misses_no_contact() {
    let (mut w, acrylic, _, abs) = world(0.3, 0.6);
    w.set_gravity(Vector::new(0.0, 0.0, -9.81)).unwrap();
    w.insert_wall(WallBuilder::plane(Vector::ZERO, Vector::Z, abs))
        .unwrap();
    for i in 0..60 {
        let (row, col) = (i % 10, i / 10);
        let c = Vector::new(
            col as f64 * (LEN + 2.0 * RAD + 1e-4),
            row as f64 * (2.0 * RAD - 1e-8),
            RAD - 1e-8,
        );
        w.insert_rod(
            RodBuilder::new(RAD, LEN, acrylic)
                .translation(c)
                .axis(Vector::X),
        )
        .unwrap();
    }
    w.use_auto_time_step().unwrap();
    let (_, most) = check(w, 2000);
    assert!(most >= 60, "{most} contacts");
}

/// The start-up pair search (a tree, no all-pairs loop) finds exactly the pairs an all-pairs
/// search finds, on a dense random cloud of rods of mixed sizes and at three gaps.
#[test]
fn the_start_up_pair_search_matches_all_pairs() {
    use rapier_rods::neighbors::rod_pairs_within;
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let axes: Vec<RodAxis> = (0..1500)
        .map(|_| RodAxis {
            center: rng.vector() * 0.02,
            axis: rng.vector().normalize(),
            half_length: LEN * (0.1 + rng.next()),
            radius: RAD * (0.2 + rng.next()),
        })
        .collect();
    for gap in [0.0, 1e-4, 2e-3] {
        let mut expected = Vec::new();
        for i in 0..axes.len() {
            for j in i + 1..axes.len() {
                let (a, b) = (&axes[i], &axes[j]);
                let (s, t) = closest_axis_parameters(a, b);
                let reach = a.radius + b.radius + gap;
                if (a.point(s) - b.point(t)).length() < reach {
                    expected.push((i, j));
                }
            }
        }
        let found = rod_pairs_within(&axes, gap);
        println!("gap {gap:e}: {} pairs", expected.len());
        assert!(
            expected.len() > 100,
            "too sparse to test: {}",
            expected.len()
        );
        assert_eq!(found, expected, "gap {gap}");
    }
}

/// A mixed pour: rods of three radii and lengths and two materials, dropped into a box with
/// skin `skin` (m) and line law `line_law`; returns the rods' poses after `steps` steps, the
/// list builds, and how many rod pairs touched in each regime (parallel, else a point pattern).
fn mixed_pour(skin: f64, line_law: LineLaw, steps: usize) -> (Vec<Pose>, u64, usize, usize) {
    let mut materials = MaterialSet::new();
    let soft = insert_soft(&mut materials);
    let stiff = materials
        .insert("stiff", Material::new(4e7, 0.25, 2500.0).unwrap())
        .unwrap();
    materials
        .set_default_pair(PairProperties::new(0.3, 0.5))
        .unwrap();
    let settings = DemSettings {
        skin: Some(skin),
        line_law,
        ..Default::default()
    };
    let mut w = RodWorld::with_settings(materials, settings).unwrap();
    w.set_gravity(Vector::new(0.0, 0.0, -9.81)).unwrap();
    open_box(&mut w, 0.03, soft);
    // rows of near-parallel rods 0.2-1.2 mm apart, moving at up to 0.5 m/s: they collide
    // within a few milliseconds, side by side (parallel) and end on and crossed (points)
    let mut rng = Rng(0x51_7cc1_b727_220a);
    for i in 0..48 {
        let (ix, iy, iz) = (i % 3, (i / 3) % 4, i / 12);
        let radius = [0.6e-3, 1e-3, 1.4e-3][(i + iy) % 3];
        let length = [3e-3, 6e-3, 4.5e-3][(i / 3) % 3];
        let material = if i % 2 == 0 { soft } else { stiff };
        let c = Vector::new(
            (ix as f64 - 1.0) * 9.5e-3,
            (iy as f64 - 1.5) * 3e-3,
            (iz as f64 + 0.5) * 3e-3 + 0.1e-3,
        );
        let axis = Vector::new(1.0, 0.1 * (rng.next() - 0.5), 0.1 * (rng.next() - 0.5));
        w.insert_rod(
            RodBuilder::new(radius, length, material)
                .translation(c)
                .axis(axis)
                .linvel(rng.vector() * 0.5),
        )
        .unwrap();
    }
    w.use_auto_time_step().unwrap();
    let (mut parallel, mut point) = (0, 0);
    for _ in 0..steps {
        w.step();
        for c in w.contacts() {
            if let ContactOther::Rod(_) = c.other {
                match c.forces.pattern {
                    ContactPattern::ParallelCylinders => parallel += 1,
                    _ => point += 1,
                }
            }
        }
    }
    let poses = w
        .dem
        .rods()
        .map(|(h, _, _)| *w.rod_body(h).position())
        .collect();
    (poses, w.dem.list_builds(), parallel, point)
}

/// The list is only a cache of candidates: a run with a skin ten times another's, and so
/// with far fewer rebuilds, ends with the same poses to the last bit (it summed the same
/// contacts in the same order),
/// on rods of mixed radii and materials (what the contact stage keeps per listed pair, their
/// radii's and materials' terms, must follow the pairs through every rebuild), with the
/// fitted line law and with the exact one (which keeps no strip).
#[test]
fn the_skin_changes_the_rebuilds_and_not_one_bit_of_the_motion() {
    let steps = 10_000;
    for law in [LineLaw::default(), LineLaw::Exact] {
        let (thin, thin_builds, parallel, point) = mixed_pour(2e-5, law, steps);
        let (thick, thick_builds, _, _) = mixed_pour(2e-4, law, steps);
        println!(
            "{law:?}: builds {thin_builds} against {thick_builds}; \
             rod contacts: {parallel} parallel, {point} point"
        );
        assert!(
            thin_builds > 3 * thick_builds,
            "{law:?}: {thin_builds} builds against {thick_builds}"
        );
        assert!(
            parallel > 100 && point > 100,
            "{law:?}: {parallel} parallel, {point} point"
        );
        for (i, (a, b)) in thin.iter().zip(&thick).enumerate() {
            assert!(
                a.translation == b.translation && a.rotation == b.rotation,
                "{law:?}, rod {i}: {a:?} against {b:?}"
            );
        }
    }
}

/// Rods sliding over a table top (a bounded face, 4 cm by 2 cm, moving at `table` m/s) at up to
/// 0.8 m/s, into each other and off its sides onto a floor 2 cm below, with skin `skin` (m);
/// returns the rods' poses after `steps` steps, the list builds, and how many rods have their
/// centre past the table's sides.
fn table_slide(skin: f64, steps: usize, table: Vector) -> (Vec<Pose>, u64, usize) {
    let mut materials = MaterialSet::new();
    let soft = insert_soft(&mut materials);
    materials
        .set_default_pair(PairProperties::new(0.3, 0.5))
        .unwrap();
    let settings = DemSettings {
        skin: Some(skin),
        ..Default::default()
    };
    let mut w = RodWorld::with_settings(materials, settings).unwrap();
    w.set_gravity(Vector::new(0.0, 0.0, -9.81)).unwrap();
    let top = Pose::from_translation(Vector::new(0.0, 0.0, -0.005));
    let mut top = WallBuilder::cuboid(Vector::new(0.02, 0.01, 0.005), top, soft);
    if table != Vector::ZERO {
        top = top.moving(WallMotion::constant(table, Vector::ZERO));
    }
    w.insert_wall(top).unwrap();
    w.insert_wall(WallBuilder::plane(
        Vector::new(0.0, 0.0, -0.02),
        Vector::Z,
        soft,
    ))
    .unwrap();
    // a 4 x 4 grid of rods lying on the top, each row's rods sliding into each other along
    // x, and the outer rows off the table along y
    let mut rng = Rng(0x007a_b1e5_11de);
    for i in 0..16 {
        let (ix, iy) = ((i % 4) as f64 - 1.5, (i / 4) as f64 - 1.5);
        // 2 mm between the ends and between the sides
        let c = Vector::new(ix * 10e-3, iy * 4e-3, RAD - 1e-7);
        let axis = Vector::new(1.0, 0.2 * (rng.next() - 0.5), 0.0);
        let v = Vector::new(rng.next() - 0.5 - ix, iy + rng.next() - 0.5, 0.0) * 0.4;
        w.insert_rod(
            RodBuilder::new(RAD, LEN, soft)
                .translation(c)
                .axis(axis)
                .linvel(v),
        )
        .unwrap();
    }
    w.use_auto_time_step().unwrap();
    for _ in 0..steps {
        w.step();
    }
    let poses: Vec<Pose> = w
        .dem
        .rods()
        .map(|(h, _, _)| *w.rod_body(h).position())
        .collect();
    let moved = table * (steps as f64 * w.time_step());
    let off = poses
        .iter()
        .map(|p| p.translation - moved)
        .filter(|p| p.x.abs() > 0.02 || p.y.abs() > 0.01)
        .count();
    (poses, w.dem.list_builds(), off)
}

/// The pair walk skips a rod pair while the rods' travel since they were last found apart is
/// below their gap then (`RodPair::apart_while`), and a face's polygon tests while a rod's
/// travel is below its room inside the polygon (`WallPair::inside_while`). A skin so thin that
/// the list is rebuilt at every step resets both before any use: the same run without them.
/// On rods that slide into each other and over the sides of a table top, still or moving
/// sideways under them (where the face's bound must not be used), the two runs end with the
/// same poses to the last bit.
#[test]
fn the_pair_walks_shortcuts_change_not_one_bit_of_the_motion() {
    let steps = 12_000;
    for table in [Vector::ZERO, Vector::new(0.0, 0.2, 0.0)] {
        let (fast, fast_builds, off) = table_slide(2e-4, steps, table);
        let (exact, exact_builds, _) = table_slide(1e-12, steps, table);
        println!(
            "table at {table:?} m/s: builds {fast_builds} against {exact_builds}; \
             {off} of 16 rods past the sides"
        );
        assert!(exact_builds as usize >= steps, "{exact_builds} builds");
        assert!(fast_builds * 20 < exact_builds, "{fast_builds} builds");
        assert!((4..16).contains(&off), "{off} rods past the table's sides");
        for (i, (a, b)) in fast.iter().zip(&exact).enumerate() {
            assert!(
                a.translation == b.translation && a.rotation == b.rotation,
                "table at {table:?}, rod {i}: {a:?} against {b:?}"
            );
        }
    }
}

/// A world of skin `skin` (m) without gravity, stepped at 10 µs, holding rod A: fixed, at the
/// origin along x, of the soft material (returned for the rods to come).
fn fixed_rod_world(skin: f64) -> (RodWorld, MaterialId) {
    let mut materials = MaterialSet::new();
    let soft = insert_soft(&mut materials);
    let settings = DemSettings {
        skin: Some(skin),
        ..Default::default()
    };
    let mut w = RodWorld::with_settings(materials, settings).unwrap();
    w.set_gravity(Vector::ZERO).unwrap();
    w.insert_rod(RodBuilder::new(RAD, LEN, soft).axis(Vector::X).fixed(true))
        .unwrap();
    w.set_time_step(1e-5).unwrap();
    (w, soft)
}

/// Two rods, A fixed along x and B on it, 2r + 0.1 nm apart, B turning so that its angle to A
/// (0.9e-7 rad at first) crosses the parallel threshold of the closest-point search
/// (`sin²θ` = 1e-14, below which the distance is measured at the middle of the common
/// stretch, slightly above the closest points), with skin `skin` (m): the contact counts at
/// each of `steps` steps, and B's pose then.
fn near_parallel(skin: f64, steps: usize) -> (Vec<usize>, Pose) {
    let (mut w, soft) = fixed_rod_world(skin);
    let tilt: f64 = 0.9e-7;
    let b = w
        .insert_rod(
            RodBuilder::new(RAD, LEN, soft)
                .translation(Vector::new(0.0, 0.0, 2.0 * RAD + 1e-10))
                .axis(Vector::new(tilt.cos(), 0.0, -tilt.sin()))
                .angvel(Vector::new(0.0, 1e-9 / 1e-5, 0.0)),
        )
        .unwrap();
    let mut counts = vec![];
    for _ in 0..steps {
        w.step();
        counts.push(w.contacts().len());
    }
    (counts, *w.rod_body(b).position())
}

/// The pair bound allows for the computed distance's excess over the true one near the
/// parallel threshold: as B turns through it, the rods touch at the same steps as without the
/// bound (a list rebuilt at every step), and B ends where it does there.
#[test]
fn nearly_parallel_rods_turning_through_the_threshold_touch_when_they_touch() {
    let (fast, fast_pose) = near_parallel(2e-4, 80);
    let (exact, exact_pose) = near_parallel(1e-12, 80);
    assert!(exact.iter().any(|&k| k > 0), "{exact:?}");
    assert_eq!(fast, exact);
    assert!(
        fast_pose == exact_pose,
        "{fast_pose:?} against {exact_pose:?}"
    );
}

/// A rod whose travel has grown large (moved 1 000 km away and back) creeping onto a crossed,
/// fixed one at 0.1 nm a step, with skin `skin` (m): the first step with a contact.
fn creep_after_travel(skin: f64, steps: usize) -> Option<usize> {
    let (mut w, soft) = fixed_rod_world(skin);
    let start = Vector::new(0.0, 0.0, 2.0 * RAD + 3e-6);
    let b = w
        .insert_rod(
            RodBuilder::new(RAD, LEN, soft)
                .translation(start)
                .axis(Vector::Y),
        )
        .unwrap();
    w.step();
    let home = *w.rod_body(b).position();
    let mut far = home;
    far.translation.x += 1e6;
    for pose in [far, home] {
        w.physics.bodies[b.body].set_position(pose, true);
        w.step();
    }
    w.physics.bodies[b.body].set_linvel(Vector::new(0.0, 0.0, -1e-10 / 1e-5), true);
    (0..steps).position(|_| {
        w.step();
        !w.contacts().is_empty()
    })
}

/// A rod's travel is summed rounding up: after 2 000 km of it, a creep of 0.1 nm a step (under
/// half an ulp of the sum) still counts, and the rods touch at the step they touch without the
/// bound.
#[test]
fn a_creep_after_a_long_travel_is_not_lost_in_the_sum() {
    let steps = 35_000;
    let fast = creep_after_travel(2e-4, steps);
    let exact = creep_after_travel(1e-12, steps);
    assert!(exact.is_some(), "no contact in {steps} steps");
    assert_eq!(fast, exact);
}
