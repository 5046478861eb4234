//! Step cost against the number of rods: rods in a closed box, no gravity, random velocities,
//! so that contacts of every pattern keep forming. Prints microseconds per DEM step (split into
//! the DEM contact stage and rapier's step), rod-steps per second, and rapier's own step cost
//! with stock contacts on the same scene (rapier's default parameters).
//!
//! `cargo run --release --example bench [-- N...]`

use rapier_rods::prelude::*;
use std::time::Instant;

const R: f64 = 1e-3;
const L: f64 = 8e-3;

/// Deterministic pseudo-random numbers in [0, 1) (xorshift), so runs compare.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Rod centres on a cubic grid of cells one rod long, axes random, speeds up to 0.5 m/s.
fn layout(n: usize) -> (f64, Vec<(Vector, Vector, Vector)>) {
    // a rod of tip-to-tip length L + 2r fits its cell in any orientation
    let cell = L + 2.0 * R + 1e-5;
    let per_side = (n as f64).cbrt().ceil() as usize;
    let half = 0.5 * cell * per_side as f64;
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut rods = Vec::with_capacity(n);
    for i in 0..n {
        let (ix, iy, iz) = (
            i % per_side,
            (i / per_side) % per_side,
            i / (per_side * per_side),
        );
        let c =
            Vector::new(ix as f64, iy as f64, iz as f64) * cell - Vector::splat(half - 0.5 * cell);
        let axis = Vector::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5).normalize();
        let v = Vector::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5) * 2.0;
        rods.push((c, axis, v));
    }
    (half, rods)
}

fn dem_scene(n: usize) -> RodWorld {
    let mut materials = MaterialSet::paper();
    materials
        .set_default_pair(PairProperties::new(0.3, 0.9))
        .unwrap();
    let (acrylic, abs) = (
        materials.id("acrylic").unwrap(),
        materials.id("abs").unwrap(),
    );
    let mut w = RodWorld::new(materials);
    w.set_gravity(Vector::ZERO);
    let (half, rods) = layout(n);
    for axis in [Vector::X, Vector::Y, Vector::Z] {
        for s in [-1.0, 1.0] {
            w.insert_wall(WallBuilder::plane(axis * (s * half), axis * -s, abs))
                .unwrap();
        }
    }
    for (c, a, v) in rods {
        w.insert_rod(
            RodBuilder::new(R, L, acrylic)
                .translation(c)
                .axis(a)
                .linvel(v),
        )
        .unwrap();
    }
    w.use_auto_time_step().unwrap();
    w
}

/// A bed: rods lying side by side on an ABS floor under gravity, in rows of 50 along y and
/// columns end to end along x, each touching its neighbours (parallel contacts) and the floor
/// (line contacts): persistent contacts, about two per rod.
fn bed_scene(n: usize) -> RodWorld {
    let mut materials = MaterialSet::paper();
    materials
        .set_default_pair(PairProperties::new(0.3, 0.6))
        .unwrap();
    let (acrylic, abs) = (
        materials.id("acrylic").unwrap(),
        materials.id("abs").unwrap(),
    );
    let mut w = RodWorld::new(materials);
    w.insert_wall(WallBuilder::cuboid(
        Vector::new(10.0, 10.0, 0.01),
        Pose::from_translation(Vector::new(0.0, 0.0, -0.01)),
        abs,
    ))
    .unwrap();
    for i in 0..n {
        let (row, col) = (i % 50, i / 50);
        let c = Vector::new(
            col as f64 * (L + 2.0 * R + 1e-3),
            row as f64 * (2.0 * R - 1e-9),
            R - 1e-9,
        );
        w.insert_rod(
            RodBuilder::new(R, L, acrylic)
                .translation(c)
                .axis(Vector::X),
        )
        .unwrap();
    }
    w.use_auto_time_step().unwrap();
    w
}

fn stock_scene(n: usize) -> PhysicsWorld {
    let mut w = PhysicsWorld::new();
    w.gravity = Vector::ZERO;
    let (half, rods) = layout(n);
    let (box_body, _) = w.insert(
        RigidBodyBuilder::fixed(),
        ColliderBuilder::cuboid(half, half, 0.01).translation(Vector::new(0.0, 0.0, -half - 0.01)),
    );
    for (pos, he) in [
        (
            Vector::new(0.0, 0.0, half + 0.01),
            Vector::new(half, half, 0.01),
        ),
        (
            Vector::new(-half - 0.01, 0.0, 0.0),
            Vector::new(0.01, half, half),
        ),
        (
            Vector::new(half + 0.01, 0.0, 0.0),
            Vector::new(0.01, half, half),
        ),
        (
            Vector::new(0.0, -half - 0.01, 0.0),
            Vector::new(half, 0.01, half),
        ),
        (
            Vector::new(0.0, half + 0.01, 0.0),
            Vector::new(half, 0.01, half),
        ),
    ] {
        w.insert_collider(
            ColliderBuilder::cuboid(he.x, he.y, he.z).translation(pos),
            Some(box_body),
        );
    }
    for (c, a, v) in rods {
        let rb = RodBuilder::new(R, L, MaterialId(0))
            .translation(c)
            .axis(a)
            .linvel(v);
        w.insert(
            rb.body(),
            ColliderBuilder::capsule_z(0.5 * L, R)
                .density(1190.0)
                .friction(0.3)
                .restitution(0.9),
        );
    }
    w.integration_parameters.length_unit = 2.0 * R;
    w
}

fn main() {
    let sizes: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let sizes = if sizes.is_empty() {
        vec![10, 100, 1000, 5000]
    } else {
        sizes
    };
    println!("scene rods  dt(s)     DEM us/step  (contacts  rapier)  rod-steps/s   contacts/step  stock us/step");
    for (scene, n) in sizes.iter().flat_map(|&n| [("gas", n), ("bed", n)]) {
        let mut w = if scene == "gas" {
            dem_scene(n)
        } else {
            bed_scene(n)
        };
        let warm = 200;
        for _ in 0..warm {
            w.step();
        }
        let steps = (2_000_000 / n).clamp(200, 20_000);
        let (mut t_dem, mut t_rapier, mut contacts) = (0.0, 0.0, 0usize);
        let start = Instant::now();
        for _ in 0..steps {
            let t0 = Instant::now();
            let p = &mut w.physics;
            w.dem.apply_forces(
                &p.integration_parameters,
                &mut p.bodies,
                &p.colliders,
                &p.narrow_phase,
            );
            let t1 = Instant::now();
            w.physics.step_with_events(&w.dem.hooks(), &());
            t_dem += (t1 - t0).as_secs_f64();
            t_rapier += t1.elapsed().as_secs_f64();
            contacts += w.dem.contacts().len();
        }
        let per_step = start.elapsed().as_secs_f64() / steps as f64;
        if std::env::var("COUNT_PAIRS").is_ok() {
            let np = &w.physics.narrow_phase;
            let walls = np
                .contact_pairs()
                .filter(|p| {
                    let c1 = &w.physics.colliders[p.collider1];
                    let c2 = &w.physics.colliders[p.collider2];
                    c1.shape().as_cuboid().is_some() || c2.shape().as_cuboid().is_some()
                })
                .count();
            eprintln!("pairs {} (with walls {walls})", np.contact_pairs().count());
        }
        let stock = if scene == "gas" {
            let mut s = stock_scene(n);
            for _ in 0..20 {
                s.step();
            }
            let stock_steps = (200_000 / n).clamp(20, 2000);
            let start = Instant::now();
            for _ in 0..stock_steps {
                s.step();
            }
            start.elapsed().as_secs_f64() / stock_steps as f64
        } else {
            f64::NAN
        };
        println!(
            "{scene:5} {n:5} {:.2e} {:10.1}  ({:8.1} {:8.1})  {:11.3e}  {:12.1}  {:13.1}",
            w.time_step(),
            per_step * 1e6,
            t_dem / steps as f64 * 1e6,
            t_rapier / steps as f64 * 1e6,
            n as f64 / per_step,
            contacts as f64 / steps as f64,
            stock * 1e6
        );
    }
}
