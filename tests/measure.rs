//! Bulk measurements on packings with known answers (lattices, closed forms), the CSV
//! packings, rod removal and sinks.

use rapier_rods::app::measure::{
    coordination, flow_rate, in_azimuthal_frame, kinetic_energy, mean_angle_deg, nematic_order,
    rod_states, volume_fraction, FlowSample, MeasureSpec, RodState,
};
use rapier_rods::app::packing::{packing_from_world, parse_packing, read_packing, write_packing};
use rapier_rods::app::region::Region;
use rapier_rods::app::sink::SinkSpec;
use rapier_rods::contact::geometry::RodAxis;
use rapier_rods::prelude::*;
use rapier_rods::ContactOther;
use std::f64::consts::PI;
use std::path::PathBuf;

fn temp(name: &str) -> PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("rapier-rods-measure");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn state(index: usize, center: Vector, axis: Vector, r: f64, l: f64) -> RodState {
    let shape = RodShape::new(r, l).unwrap();
    RodState {
        index,
        axis: RodAxis {
            center,
            axis: axis.normalize(),
            half_length: 0.5 * l,
            radius: r,
        },
        mass: shape.mass(1000.0),
        inertia: shape.principal_inertia(1000.0),
        linvel: Vector::ZERO,
        angvel: Vector::ZERO,
    }
}

/// A simple-cubic lattice of n³ spheres of radius r at spacing a, centres at (i + 1/2) a.
fn lattice(n: usize, r: f64, a: f64) -> Vec<RodState> {
    let mut out = Vec::new();
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let c = Vector::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * a;
                out.push(state(out.len(), c, Vector::Z, r, 0.0));
            }
        }
    }
    out
}

#[test]
fn simple_cubic_spheres_fill_pi_over_six() {
    let (n, a) = (6, 1e-3);
    let rods = lattice(n, 0.5 * a, a);
    // cells whole: every sphere inside
    let whole = Region::Box {
        min: [0.0; 3],
        max: [n as f64 * a; 3],
    };
    let (phi, _) = volume_fraction(&rods, &whole);
    assert!((phi / (PI / 6.0) - 1.0).abs() < 1e-12, "{phi}");
    // faces through the sphere centres: halves, quarters and eighths at the faces, edges
    // and corners, still π/6
    let cut = Region::Box {
        min: [0.5 * a; 3],
        max: [(n as f64 - 0.5) * a; 3],
    };
    let (phi, inside) = volume_fraction(&rods, &cut);
    assert!((phi / (PI / 6.0) - 1.0).abs() < 1e-9, "{phi}");
    let sphere = 4.0 / 3.0 * PI * (0.5 * a).powi(3);
    assert!((inside / (((n - 1) as f64).powi(3) * sphere) - 1.0).abs() < 1e-9);
    // a cylinder region over the whole box: only the spheres it holds or cuts count
    let cyl = Region::Cylinder {
        base: [3e-3, 3e-3, 0.0],
        axis: [0.0, 0.0, 1.0],
        radius: 3e-3,
        height: 6e-3,
    };
    let (phi, _) = volume_fraction(&rods, &cyl);
    assert!((phi - PI / 6.0).abs() < 0.05, "{phi}");
}

#[test]
fn a_face_through_rod_centres_halves_them() {
    let (r, l) = (1e-4, 6e-4);
    // a layer of tilted rods, centres on the plane x = 0
    let rods: Vec<RodState> = (0..50)
        .map(|i| {
            let t = i as f64 * 0.37;
            state(
                i,
                Vector::new(0.0, (i % 7) as f64 * 2e-3, (i / 7) as f64 * 2e-3),
                Vector::new(t.cos(), t.sin(), 0.4),
                r,
                l,
            )
        })
        .collect();
    let region = Region::Box {
        min: [0.0, -1e-3, -1e-3],
        max: [1e-3, 1.5e-2, 1.6e-2],
    };
    let (_, inside) = volume_fraction(&rods, &region);
    let half = 0.5 * 50.0 * RodShape::new(r, l).unwrap().volume();
    assert!((inside / half - 1.0).abs() < 1e-9, "{inside} vs {half}");
}

fn sphere_world(n: usize, r: f64, overlap: f64) -> RodWorld {
    let mut world = RodWorld::new(MaterialSet::paper());
    world.set_gravity(Vector::ZERO).unwrap();
    let brass = world.dem.materials().id("brass").unwrap();
    let a = 2.0 * r - overlap;
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let c = Vector::new(i as f64, j as f64, k as f64) * a;
                world
                    .insert_rod(RodBuilder::new(r, 0.0, brass).translation(c))
                    .unwrap();
            }
        }
    }
    world
}

#[test]
fn touching_simple_cubic_spheres_have_six_neighbours() {
    let (n, r) = (5, 1e-3);
    let mut world = sphere_world(n, r, 1e-7);
    world.step();
    let rods = rod_states(&world);
    let a = 2.0 * r - 1e-7;
    let mut flags = Vec::new();
    // interior spheres (centres strictly inside the 3x3x3 core)
    let core = Region::Box {
        min: [0.5 * a; 3],
        max: [(n as f64 - 1.5) * a; 3],
    };
    let z = coordination(&rods, world.contacts(), &core, 0.0, &mut flags);
    assert_eq!(z.rods, 27);
    assert_eq!(z.rod_contacts, 6.0);
    assert_eq!(z.wall_contacts, 0.0);
    // all: 3 n² (n - 1) bonds, two ends each
    let all = Region::Box {
        min: [-a; 3],
        max: [n as f64 * a; 3],
    };
    let z = coordination(&rods, world.contacts(), &all, 0.0, &mut flags);
    let bonds = 3 * n * n * (n - 1);
    assert_eq!(z.rod_contacts, (2 * bonds) as f64 / (n * n * n) as f64);
}

#[test]
fn nematic_order_of_known_sets() {
    let all = Region::Box {
        min: [-10.0; 3],
        max: [10.0; 3],
    };
    let set = |axes: Vec<Vector>| -> Vec<RodState> {
        axes.into_iter()
            .enumerate()
            .map(|(i, u)| state(i, Vector::ZERO, u, 1e-3, 2e-3))
            .collect()
    };
    // all aligned (and reversed: the same rods): S2 = 1, director the axis
    let d = Vector::new(1.0, -2.0, 0.5).normalize();
    let o = nematic_order(
        &set((0..10).map(|i| if i % 2 == 0 { d } else { -d }).collect()),
        &all,
    )
    .unwrap();
    assert!((o.s2 - 1.0).abs() < 1e-12 && o.director.dot(d).abs() > 1.0 - 1e-12);
    // evenly spread in the xy-plane: <uu> = diag(1/2, 1/2, 0), so Q = diag(1/4, 1/4, -1/2):
    // S2 = 1/4 (twice), the plane's normal the eigenvector of -1/2
    let planar = set((0..90)
        .map(|i| {
            let t = i as f64 * PI / 90.0;
            Vector::new(t.cos(), t.sin(), 0.0)
        })
        .collect());
    let o = nematic_order(&planar, &all).unwrap();
    for (got, want) in o.eigenvalues.iter().zip([0.25, 0.25, -0.5]) {
        assert!((got - want).abs() < 1e-12, "{:?}", o.eigenvalues);
    }
    assert!(o.eigenvectors[2].z.abs() > 1.0 - 1e-12);
    // a Fibonacci sphere, isotropic to O(1/N)
    let n = 2000;
    let fib = set((0..n)
        .map(|i| {
            let z = 1.0 - (2.0 * i as f64 + 1.0) / n as f64;
            let phi = i as f64 * PI * (3.0 - 5f64.sqrt());
            let s = (1.0 - z * z).sqrt();
            Vector::new(s * phi.cos(), s * phi.sin(), z)
        })
        .collect());
    let o = nematic_order(&fib, &all).unwrap();
    assert!(o.s2.abs() < 5.0 / n as f64, "{}", o.s2);
    assert!(o.eigenvalues.iter().sum::<f64>().abs() < 1e-12);
    // only the rods inside count
    let none = Region::Box {
        min: [5.0; 3],
        max: [6.0; 3],
    };
    assert!(nematic_order(&fib, &none).is_none());
}

#[test]
fn mean_angle_to_a_direction() {
    let all = Region::Box {
        min: [-1.0; 3],
        max: [1.0; 3],
    };
    let at = |deg: f64, i: usize| {
        let (t, p) = (deg.to_radians(), i as f64);
        let u = Vector::new(t.cos(), t.sin() * p.cos(), t.sin() * p.sin());
        // every other rod reversed: same rod
        state(i, Vector::ZERO, if i % 2 == 0 { u } else { -u }, 1e-3, 1e-3)
    };
    let rods: Vec<RodState> = (0..20).map(|i| at(30.0, i)).collect();
    let m = mean_angle_deg(&rods, &all, Vector::new(2.0, 0.0, 0.0)).unwrap();
    assert!((m - 30.0).abs() < 1e-9, "{m}");
    // isotropic: E[acos |x|] with |x| uniform in [0, 1] is 1 rad
    let n = 4000;
    let fib: Vec<RodState> = (0..n)
        .map(|i| {
            let z = 1.0 - (2.0 * i as f64 + 1.0) / n as f64;
            let phi = i as f64 * PI * (3.0 - 5f64.sqrt());
            let s = (1.0 - z * z).sqrt();
            state(
                i,
                Vector::ZERO,
                Vector::new(s * phi.cos(), s * phi.sin(), z),
                1e-3,
                1e-3,
            )
        })
        .collect();
    let m = mean_angle_deg(&fib, &all, Vector::Z).unwrap();
    assert!((m - 1f64.to_degrees()).abs() < 0.05, "{m}");
}

/// Rods on a ring about a tilted line through an off-origin point, each at `tilt` degrees from
/// the ring's tangent towards the axis (the angle a drum's rods make with their azimuthal flow).
fn ring(point: Vector, axis: Vector, tilt: f64, n: usize) -> Vec<RodState> {
    let axis = axis.normalize();
    let e1 = axis.any_orthonormal_vector();
    let e2 = axis.cross(e1);
    (0..n)
        .map(|i| {
            let phi = 2.0 * PI * i as f64 / n as f64;
            let e_r = e1 * phi.cos() + e2 * phi.sin();
            let e_phi = axis.cross(e_r);
            let t = tilt.to_radians();
            // every other rod reversed: the same rod
            let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
            let u = (e_phi * t.cos() + axis * t.sin()) * sign;
            state(
                i,
                point + e_r * 0.05 + axis * (0.01 * i as f64 / n as f64),
                u,
                1e-3,
                4e-3,
            )
        })
        .collect()
}

#[test]
fn a_ring_of_tangent_rods_is_aligned_in_the_azimuthal_frame() {
    let all = Region::Box {
        min: [-1.0; 3],
        max: [1.0; 3],
    };
    let (point, axis) = (Vector::new(0.02, -0.01, 0.03), Vector::new(0.3, 1.0, -0.2));
    let mut local = Vec::new();
    for tilt in [0.0, 20.0, 90.0] {
        let rods = ring(point, axis, tilt, 36);
        in_azimuthal_frame(&rods, point, axis.normalize(), &mut local);
        // one local direction for every rod: S2 = 1, at `tilt` from e_phi (the local y)
        let order = nematic_order(&local, &all).unwrap();
        assert!(
            (order.s2 - 1.0).abs() < 1e-9,
            "tilt {tilt}: S2 {}",
            order.s2
        );
        let m = mean_angle_deg(&local, &all, Vector::Y).unwrap();
        assert!((m - tilt).abs() < 1e-6, "tilt {tilt}: {m}");
        // centres untouched
        assert!(rods
            .iter()
            .zip(&local)
            .all(|(a, b)| a.axis.center == b.axis.center));
    }
    // in world components the tangent ring is a planar set: S2 = 1/4 (see nematic_order)
    let world = nematic_order(&ring(point, axis, 0.0, 36), &all).unwrap();
    assert!((world.s2 - 0.25).abs() < 1e-9, "{}", world.s2);
    // a scene's azimuthal flow direction is read, and a zero axis is refused by name
    let spec = |axis: &str| -> MeasureSpec {
        serde_json::from_str(&format!(
            r#"{{ "region": {{ "box": {{ "min": [-1,-1,-1], "max": [1,1,1] }} }}, "interval": 0.01,
                 "flow_direction": {{ "azimuthal": {{ "point": [0, 0, 0], "axis": {axis} }} }} }}"#
        ))
        .unwrap()
    };
    assert!(spec("[0, 1, 0]").recorder("measure[0]").is_ok());
    let e = spec("[0, 0, 0]")
        .recorder("measure[0]")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("measure[0].flow_direction.azimuthal.axis"),
        "{e}"
    );
    let typo: Result<MeasureSpec, _> = serde_json::from_str(
        r#"{ "region": { "box": { "min": [0,0,0], "max": [1,1,1] } }, "interval": 0.01,
             "flow_direction": { "azimuth": { "point": [0, 0, 0], "axis": [0, 1, 0] } } }"#,
    );
    assert!(typo.is_err());
}

#[test]
fn kinetic_energy_matches_rapier() {
    let mut world = RodWorld::new(MaterialSet::paper());
    let brass = world.dem.materials().id("brass").unwrap();
    for i in 0..5 {
        let t = i as f64;
        world
            .insert_rod(
                RodBuilder::new(1e-3, 0.02, brass)
                    .translation(Vector::new(0.05 * t, 0.0, 0.0))
                    .axis(Vector::new(t.cos(), t.sin(), 0.3 * t))
                    .linvel(Vector::new(0.1 * t, -0.2, 0.3))
                    .angvel(Vector::new(3.0, -t, 2.0)),
            )
            .unwrap();
    }
    let all = Region::Box {
        min: [-1.0; 3],
        max: [1.0; 3],
    };
    let e = kinetic_energy(&rod_states(&world), &all);
    let rapier = world.kinetic_energy();
    assert!(
        ((e.translational + e.rotational) / rapier - 1.0).abs() < 1e-10,
        "{e:?} vs {rapier}"
    );
    assert_eq!(e.rods, 5);
    // the translational part alone, by hand
    let m = RodShape::new(1e-3, 0.02)
        .unwrap()
        .mass(world.dem.materials()[brass].density);
    let by_hand: f64 = (0..5)
        .map(|i| 0.5 * m * (0.01 * (i * i) as f64 + 0.04 + 0.09))
        .sum();
    assert!((e.translational / by_hand - 1.0).abs() < 1e-12);
}

#[test]
fn flow_rate_of_counts() {
    // steady: 3 rods of 2 g every 0.1 s
    let steady: Vec<FlowSample> = (0..=20)
        .map(|i| FlowSample {
            time: 0.1 * i as f64,
            count: 3.0 * i as f64,
            mass: 0.006 * i as f64,
        })
        .collect();
    let f = flow_rate(&steady, 0.5, 1.5).unwrap();
    assert!((f.mass_rate - 0.06).abs() < 1e-12 && (f.count_rate - 30.0).abs() < 1e-9);
    assert!((f.mass_uncertainty.unwrap() - 0.06 / 30f64.sqrt()).abs() < 1e-12);
    // Poisson arrivals at 200 per second (exponential gaps from a fixed LCG): the rate is
    // within a few of its stated uncertainties
    let mut state = 2024u64;
    let mut uniform = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    let (mut t, mut n, mut samples) = (0.0, 0.0, vec![FlowSample::default()]);
    let mut next_sample = 0.01;
    while t < 10.0 {
        t += -uniform().ln() / 200.0;
        while next_sample < t && next_sample <= 10.0 {
            samples.push(FlowSample {
                time: next_sample,
                count: n,
                mass: n * 1e-3,
            });
            next_sample += 0.01;
        }
        n += 1.0;
    }
    let f = flow_rate(&samples, 0.0, 10.0).unwrap();
    let sigma = f.mass_uncertainty.unwrap();
    assert!(
        (f.mass_rate - 0.2).abs() < 4.0 * sigma,
        "{} ± {sigma}",
        f.mass_rate
    );
    assert!((sigma / (0.2 / 2000f64.sqrt()) - 1.0).abs() < 0.1);
}

fn three_in_a_row() -> (RodWorld, Vec<RodHandle>) {
    let mut world = RodWorld::new(MaterialSet::paper());
    world.set_gravity(Vector::ZERO).unwrap();
    let brass = world.dem.materials().id("brass").unwrap();
    let handles = (0..4)
        .map(|i| {
            world
                .insert_rod(RodBuilder::new(1e-3, 0.0, brass).translation(Vector::new(
                    i as f64 * 1.9999e-3,
                    0.0,
                    0.0,
                )))
                .unwrap()
        })
        .collect();
    (world, handles)
}

#[test]
fn a_removed_rod_touches_nothing_and_the_others_keep_their_indices() {
    let (mut world, h) = three_in_a_row();
    world.step();
    let pairs = |w: &RodWorld| {
        let mut p: Vec<(u32, u32)> = w
            .contacts()
            .iter()
            .map(|c| match c.other {
                ContactOther::Rod(j) => (c.rod1, j),
                ContactOther::Wall(..) => panic!("no walls here"),
            })
            .collect();
        p.sort();
        p
    };
    assert_eq!(pairs(&world), vec![(0, 1), (1, 2), (2, 3)]);
    world.remove_rod(h[1]).unwrap();
    // the last step's contacts of the removed rod are gone at once
    assert_eq!(pairs(&world), vec![(2, 3)]);
    for _ in 0..3 {
        world.step();
        assert_eq!(pairs(&world), vec![(2, 3)]);
    }
    assert!(world.dem.is_removed(1) && !world.dem.is_removed(2));
    assert_eq!(world.dem.rods().nth(3).unwrap().0, h[3]);
    assert_eq!(world.dem.present_rods().count(), 3);
    // its body and its collider left rapier's sets (a detached proxy collider too)
    assert!(world.physics.bodies.get(h[1].body).is_none());
    assert!(world.physics.colliders.get(h[1].collider).is_none());
    assert_eq!(world.physics.colliders.len(), 3);
    // rod 0 lost its only neighbour: nothing pushes it any more
    let v0 = world.rod_body(h[0]).linvel();
    world.step();
    assert_eq!(world.rod_body(h[0]).linvel(), v0);
    // removing twice, or a stranger, is refused by name
    let e = world.remove_rod(h[1]).unwrap_err().to_string();
    assert!(
        e.contains("rods[1]") && e.contains("already removed"),
        "{e}"
    );
    // energies skip the removed rod instead of failing
    assert!(world.kinetic_energy().is_finite() && world.potential_energy().is_finite());
}

#[test]
fn a_sink_removes_and_counts_the_rods_that_enter_it() {
    let mut world = RodWorld::new(MaterialSet::paper());
    let brass = world.dem.materials().id("brass").unwrap();
    // ten rods falling at different heights, free fall only (far apart)
    let mut heights = Vec::new();
    for i in 0..10 {
        let z = 0.01 + 0.004 * i as f64;
        heights.push(z);
        world
            .insert_rod(RodBuilder::new(1e-3, 4e-3, brass).translation(Vector::new(
                0.02 * i as f64,
                0.0,
                z,
            )))
            .unwrap();
    }
    world.use_auto_time_step().unwrap();
    let spec: SinkSpec = serde_json::from_str(
        r#"{ "region": { "box": { "min": [-1, -1, -1], "max": [1, 1, 0] } }, "interval": 0.001 }"#,
    )
    .unwrap();
    let mut sink = spec.sink("sinks[0]").unwrap();
    let duration = 0.08;
    while world.time() < duration {
        world.step();
        sink.apply(&mut world).unwrap();
        sink.record(world.time());
    }
    // independently: a rod has entered when its centre fell past z = 0, z - g t²/2 < 0
    let g = 9.81;
    let fallen = heights
        .iter()
        .filter(|z| **z - 0.5 * g * world.time().powi(2) < 0.0)
        .count();
    assert!(fallen > 2 && fallen < 10, "{fallen}");
    assert_eq!(sink.count as usize, fallen);
    let m = RodShape::new(1e-3, 4e-3)
        .unwrap()
        .mass(world.dem.materials()[brass].density);
    assert!((sink.mass / (fallen as f64 * m) - 1.0).abs() < 1e-12);
    assert_eq!(world.dem.present_rods().count(), 10 - fallen);
    // the removed ones are the lowest, by index
    for i in 0..10 {
        assert_eq!(world.dem.is_removed(i), i < fallen, "rod {i}");
    }
    let s = sink.series();
    assert!(s.len() >= 79 && s.windows(2).all(|w| w[1].count >= w[0].count));
    let path = temp("sink.csv");
    sink.write_csv(&path).unwrap();
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("time_s,count,mass_kg,mass_rate_kg_s"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), s.len());
    // the rate column: rods taken since the previous row, times one rod's mass (from its
    // shape), over the rows' time step; empty on the first row
    assert_eq!(rows[0][3], "");
    let mut rates_with_a_rod = 0;
    for pair in rows.windows(2) {
        let value = |row: &[&str], k: usize| row[k].parse::<f64>().unwrap();
        let taken = value(&pair[1], 1) - value(&pair[0], 1);
        let expected = taken * m / (value(&pair[1], 0) - value(&pair[0], 0));
        let rate = value(&pair[1], 3);
        assert!(
            (rate - expected).abs() <= 1e-9 * expected.abs().max(m),
            "{rate} against {expected}"
        );
        rates_with_a_rod += usize::from(taken > 0.0);
    }
    assert!(rates_with_a_rod >= 2, "{rates_with_a_rod}");
}

#[test]
fn packing_round_trip_is_exact() {
    let mut world = RodWorld::new(MaterialSet::paper());
    let brass = world.dem.materials().id("brass").unwrap();
    let abs = world.dem.materials().id("abs").unwrap();
    for i in 0..30 {
        let t = 0.1 + i as f64;
        world
            .insert_rod(
                RodBuilder::new(
                    1e-3 * (1.0 + 0.01 * t),
                    0.01 / t,
                    if i % 3 == 0 { abs } else { brass },
                )
                .translation(Vector::new(0.013 * t, 1.0 / 3.0, -t * 1e-7))
                .axis(Vector::new(t.sin(), t.cos(), 0.1 * t))
                .linvel(Vector::new(1e-9 * t, -0.0, 2.0 / 7.0))
                .angvel(Vector::new(t, 1e12, 0.0)),
            )
            .unwrap();
    }
    let rods = packing_from_world(&world);
    for velocities in [true, false] {
        let path = temp(&format!("packing-{velocities}.csv"));
        write_packing(&path, &rods, velocities).unwrap();
        let back = read_packing(&path).unwrap();
        if velocities {
            assert_eq!(back, rods);
            // bit for bit, the signs of zeros too (== takes -0 for 0)
            let bits = |v: Vector| v.to_array().map(f64::to_bits);
            assert!(rods
                .iter()
                .any(|r| r.velocity.y == 0.0 && r.velocity.y.is_sign_negative()));
            for (a, b) in back.iter().zip(&rods) {
                assert_eq!(bits(a.velocity), bits(b.velocity));
                assert_eq!(bits(a.position), bits(b.position));
            }
        } else {
            for (a, b) in back.iter().zip(&rods) {
                assert_eq!(
                    (a.position, a.axis, a.radius, a.length),
                    (b.position, b.axis, b.radius, b.length)
                );
                assert_eq!(a.velocity, Vector::ZERO);
            }
        }
        // read -> write gives the same bytes
        let again = temp(&format!("packing-again-{velocities}.csv"));
        write_packing(&again, &back, velocities).unwrap();
        assert_eq!(
            std::fs::read(&path).unwrap(),
            std::fs::read(&again).unwrap()
        );
    }
    // an axis of any length is normalised; a unit one is kept as written
    let p = parse_packing("x,y,z,ax,ay,az,radius,length,material\n0,0,0,0,3,4,1e-3,0,brass\n0,0,0,0.6,0.8,0,1e-3,0,brass\n").unwrap();
    assert_eq!(p[0].axis, Vector::new(0.0, 0.6, 0.8));
    assert_eq!(p[1].axis, Vector::new(0.6, 0.8, 0.0));
    let builders = rapier_rods::app::packing::packing_builders(&p, world.dem.materials()).unwrap();
    assert_eq!(builders.len(), 2);
}

#[test]
fn bad_packings_name_line_and_column() {
    let head = "x,y,z,ax,ay,az,radius,length,material\n";
    let err = |body: &str| {
        parse_packing(&format!("{head}{body}"))
            .unwrap_err()
            .to_string()
    };
    let e = err("0,0,0,0,0,1,1e-3,0,brass\n0,0,0,0,abc,1,1e-3,0,brass\n");
    assert!(
        e.contains("line 3") && e.contains("column ay") && e.contains("\"abc\""),
        "{e}"
    );
    let e = err("0,0,0,0,0,0,1e-3,0,brass\n");
    assert!(e.contains("line 2") && e.contains("zero"), "{e}");
    let e = err("0,0,0,0,0,1,-1e-3,0,brass\n");
    assert!(e.contains("column radius"), "{e}");
    let e = err("0,0,0,0,0,1,1e-3,0\n");
    assert!(e.contains("line 2"), "{e}");
    let e = parse_packing("x,y,z,ax,ay,az,radius,length,material,vx\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("line 1") && e.contains("column vy") && e.contains("vx, vy, vz"),
        "{e}"
    );
    let e = parse_packing("x,y,z,ax,ay,az,radius,length,material,colour\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("column colour") && e.contains("unknown"), "{e}");
    let e = parse_packing("x,y,z,ax,ay,az,radius,material\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("column length") && e.contains("missing"), "{e}");
    let e = read_packing(&temp("does-not-exist.csv"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("does-not-exist.csv") && e.contains("cannot read"),
        "{e}"
    );
    // a material the scene does not know, named by line
    let p = parse_packing(&format!(
        "{head}0,0,0,0,0,1,1e-3,0,brass\n0,0,0,0,0,1,1e-3,0,steel\n"
    ))
    .unwrap();
    let e = rapier_rods::app::packing::packing_builders(&p, &MaterialSet::paper())
        .unwrap_err()
        .to_string();
    assert!(e.contains("packing line 3") && e.contains("steel"), "{e}");
}

#[test]
fn the_recorder_samples_at_its_interval_and_writes_whole() {
    let (n, r) = (3, 1e-3);
    let mut world = sphere_world(n, r, 1e-7);
    let dt = world.use_auto_time_step().unwrap();
    let spec: MeasureSpec = serde_json::from_str(
        r#"{ "region": { "box": { "min": [-0.01, -0.01, -0.01], "max": [0.01, 0.01, 0.01] } },
             "interval": 1e-5, "flow_direction": [0, 0, 1] }"#,
    )
    .unwrap();
    let mut rec = spec.recorder("measure[0]").unwrap();
    while world.time() < 5e-5 - 1e-12 {
        world.step();
        rec.sample(&world);
    }
    let rows = rec.rows();
    // one row per due time k 1e-5 up to the end, each at the first step at or after it
    let due = (world.time() / 1e-5 + 1e-9).floor() as usize + 1;
    assert_eq!(
        rows.len(),
        due,
        "{:?}",
        rows.iter().map(|r| r.time).collect::<Vec<_>>()
    );
    for (k, row) in rows.iter().enumerate() {
        let t = k as f64 * 1e-5;
        assert!(
            row.time >= t - 1e-9 * dt && row.time < t + dt * 1.000001,
            "{k}: {}",
            row.time
        );
    }
    let sphere = 4.0 / 3.0 * PI * r * r * r;
    assert!((rows[0].volume_fraction / (27.0 * sphere / 8e-6) - 1.0).abs() < 1e-9);
    assert_eq!(rows[0].rods, 27);
    // 3 n²(n-1) bonds, two ends each, over n³ rods
    assert!((rows[0].coordination - 2.0 * 54.0 / 27.0).abs() < 1e-12);
    let path = temp("measure.csv");
    rec.write_csv(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(
        text.lines().next(),
        Some(
            "time_s,rods,volume_fraction,coordination,wall_coordination,s2,director_x,\
             director_y,director_z,mean_angle_deg,kinetic_translational_J,kinetic_rotational_J,\
             kinetic_total_J"
        )
    );
    assert_eq!(text.lines().count(), due + 1);
    let bad: Result<MeasureSpec, _> = serde_json::from_str(
        r#"{ "region": { "box": { "min": [0,0,0], "max": [1,1,1] } }, "interval": -1 }"#,
    );
    let e = bad.unwrap().recorder("measure[0]").unwrap_err().to_string();
    assert!(e.starts_with("measure[0].interval = -1"), "{e}");
}

#[test]
fn a_plane_counter_counts_net_crossings_with_their_mass() {
    use rapier_rods::app::measure::PlaneCounter;
    let mut world = RodWorld::new(MaterialSet::paper());
    world.set_gravity(Vector::ZERO).unwrap();
    let brass = world.dem.materials().id("brass").unwrap();
    // two rods cross z = 0 upwards, one downwards, one moves along the plane's side
    for (x, z, vz) in [
        (0.0, -0.001, 1.0),
        (0.1, -0.002, 1.0),
        (0.2, 0.001, -1.0),
        (0.3, 0.001, 0.0),
    ] {
        world
            .insert_rod(
                RodBuilder::new(1e-3, 0.0, brass)
                    .translation(Vector::new(x, 0.0, z))
                    .linvel(Vector::new(0.5, 0.0, vz)),
            )
            .unwrap();
    }
    let dt = world.use_auto_time_step().unwrap();
    let mut counter = PlaneCounter::new(Vector::ZERO, Vector::new(0.0, 0.0, 2.0));
    counter.update(&world);
    while world.time() < 0.003 {
        world.step();
        counter.update(&world);
    }
    assert!(dt < 1e-4);
    let m = RodShape::new(1e-3, 0.0)
        .unwrap()
        .mass(world.dem.materials()[brass].density);
    assert_eq!(counter.count, 1);
    assert!((counter.mass - m).abs() < 1e-15);
    assert_eq!(counter.sample(0.003).count, 1.0);
}

#[test]
fn mean_and_sample_standard_deviation() {
    use rapier_rods::app::measure::mean_sd;
    // the textbook set: mean 5, sum of squared deviations 32, sample sd sqrt(32/7)
    let (m, sd) = mean_sd(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]);
    assert_eq!(m, 5.0);
    assert!((sd - (32.0f64 / 7.0).sqrt()).abs() < 1e-15, "{sd}");
    assert_eq!(mean_sd(&[3.5]), (3.5, 0.0));
}
