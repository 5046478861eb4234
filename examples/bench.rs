//! Step cost against the number of rods, beside rapier integrating the same bodies without
//! colliders (the limit for a plugin whose integrator is rapier's).
//!
//! - *gas*: acrylic rods (r = 1 mm, L = 8 mm) in a closed ABS box of six planes, no gravity,
//!   random directions and speeds up to 0.9 m/s: contacts of every pattern keep forming;
//! - *bed*: the first stage's bed, kept for comparison: the same rods side by side on an ABS
//!   floor (a cuboid) under gravity, in rows of 50 at a pitch of 2r - 1 nm, placed 1 nm into
//!   the floor (so they hop on it at first, in and out of contact with it and their neighbours);
//! - *packed*: rods at rest in persistent contact: about half of them on the floor in rows of
//!   50 (0.5 mm apart), the others a second layer in the grooves, each touching two below; per
//!   rod about half a wall line contact and one parallel rod-rod line contact
//!   (`--profile rest` steps the lower layer alone: one persistent wall line contact per rod);
//! - *limit*: the bodies of the scene in a rapier world without colliders, same step.
//!
//! Every size runs `--reps` times, scenes interleaved (gas, bed, limit, gas, ...), so that the
//! ratios compare measurements taken close together on a shared machine. Prints a markdown
//! table: rod-steps per second (median of the repetitions, and the range), the DEM stage and
//! rapier's step per step, contacts per step, list builds, and the ratio to the limit.
//!
//! `cargo run --release --example bench [-- [--reps N] [--narrow-phase] [--coulomb] [--no-records] N...]`
//! (default sizes 1000 10000 50000 100000, 3 repetitions)
//!
//! `cargo run --release --example bench -- --parallel [--reps N] N...` times the contact stage
//! serial against parallel (rayon's pool, all cores; `RAYON_NUM_THREADS` sets it) on the
//! same worlds, interleaved, for the gas and the packed bed.
//!
//! `cargo run --release --example bench -- --profile gas|bed|packed|rest N STEPS [limit|rapier|writes] [--warm W] [--chunk K] [--coulomb] [--no-records]`
//! steps one scene of N rods for a profiler (after W untimed steps) and prints its time a
//! step; `limit` steps its bodies without colliders instead, `rapier` rapier's step alone in the DEM's world (no DEM stage
//! between the steps), `writes` rapier's step with only the DEM's force writes between the
//! steps, timed apart from the writes (what rapier's change tracking of the written bodies
//! costs its step). `--chunk K` times the steps in chunks of K and prints the fastest chunk's
//! time a step instead of the mean: on a shared machine whose speed changes within a run, the
//! least disturbed stretch.
//!
//! `--coulomb`, in any of these modes and at any place among the arguments, gives every pair
//! the paper's Coulomb friction (eq 7) instead of the default Mindlin spring: the first stage's
//! only tangential law, for comparing with its binary law for law. `--no-records`, likewise,
//! runs the DEM without its per-contact records (`DemPipeline::set_contact_records(false)`; the
//! contact counts then read 0).

use rapier_rods::contact::TangentialModel;
use rapier_rods::prelude::*;
use std::sync::OnceLock;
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

fn settings(narrow_phase: bool) -> DemSettings {
    DemSettings {
        candidates: if narrow_phase {
            CandidateSource::NarrowPhase
        } else {
            CandidateSource::NeighborList
        },
        ..Default::default()
    }
}

/// The tangential law of every pair: the default Mindlin spring, or with `--coulomb` the
/// paper's Coulomb friction (eq 7), the only one the first stage had (for a like-for-like
/// comparison with its binary).
static TANGENTIAL: OnceLock<TangentialModel> = OnceLock::new();

/// Whether the DEM keeps its per-contact records: yes, or no with `--no-records`.
static RECORDS: OnceLock<bool> = OnceLock::new();

fn materials(restitution: f64) -> MaterialSet {
    let mut m = MaterialSet::paper();
    m.set_default_pair(PairProperties {
        tangential: *TANGENTIAL.get_or_init(TangentialModel::default),
        ..PairProperties::new(0.3, restitution)
    })
    .unwrap();
    m
}

/// Rod centres on a cubic grid of cells one rod long, axes random, speeds up to 0.9 m/s.
fn gas(n: usize, narrow_phase: bool) -> RodWorld {
    let cell = L + 2.0 * R + 1e-5; // a rod fits its cell in any orientation
    let per_side = (n as f64).cbrt().ceil() as usize;
    let half = 0.5 * cell * per_side as f64;
    let materials = materials(0.9);
    let (acrylic, abs) = (
        materials.id("acrylic").unwrap(),
        materials.id("abs").unwrap(),
    );
    let mut w = RodWorld::with_settings(materials, settings(narrow_phase)).unwrap();
    w.dem.set_contact_records(*RECORDS.get_or_init(|| true));
    w.set_gravity(Vector::ZERO).unwrap();
    for axis in [Vector::X, Vector::Y, Vector::Z] {
        for s in [-1.0, 1.0] {
            w.insert_wall(WallBuilder::plane(axis * (s * half), axis * -s, abs))
                .unwrap();
        }
    }
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut random = || Vector::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5);
    for i in 0..n {
        let (ix, iy, iz) = (
            i % per_side,
            (i / per_side) % per_side,
            i / (per_side * per_side),
        );
        let c =
            Vector::new(ix as f64, iy as f64, iz as f64) * cell - Vector::splat(half - 0.5 * cell);
        let axis = random().normalize();
        let v = random() * 1.8;
        w.insert_rod(
            RodBuilder::new(R, L, acrylic)
                .translation(c)
                .axis(axis)
                .linvel(v),
        )
        .unwrap();
    }
    w.use_auto_time_step().unwrap();
    w
}

/// Rods lying side by side on an ABS floor, rows of 50 along y (0.5 mm apart, more than the
/// skin), columns end to end along x, each resting on the floor from the first step (placed
/// touching, they settle without leaving it). `packed`: half of the rods form a second layer,
/// each in the groove between two rods of the first, touching both: two parallel rod-rod line
/// contacts per upper rod.
fn bed(n: usize, narrow_phase: bool, packed: bool) -> RodWorld {
    rows_on_floor(n, narrow_phase, packed, 2.0 * R + 5e-4, 0.0)
}

/// The first stage's bed: one layer at a pitch of 2r - 1 nm, 1 nm into the floor.
fn first_stage_bed(n: usize, narrow_phase: bool) -> RodWorld {
    rows_on_floor(n, narrow_phase, false, 2.0 * R - 1e-9, 1e-9)
}

fn rows_on_floor(n: usize, narrow_phase: bool, packed: bool, pitch: f64, sink: f64) -> RodWorld {
    let materials = materials(0.6);
    let (acrylic, abs) = (
        materials.id("acrylic").unwrap(),
        materials.id("abs").unwrap(),
    );
    let mut w = RodWorld::with_settings(materials, settings(narrow_phase)).unwrap();
    w.dem.set_contact_records(*RECORDS.get_or_init(|| true));
    let columns = n.div_ceil(50) as f64;
    let reach = columns * (L + 2.0 * R + 1e-3);
    w.insert_wall(WallBuilder::cuboid(
        Vector::new(reach + 1.0, 1.0, 0.01),
        Pose::from_translation(Vector::new(0.0, 0.0, -0.01)),
        abs,
    ))
    .unwrap();
    // the upper layer's height: its centre 2R from the two lower centres pitch apart
    let upper = R + ((2.0 * R).powi(2) - (0.5 * pitch).powi(2)).sqrt();
    // whole columns of 50 below, with room for the rest in their 49 grooves each
    let lower_count = if packed {
        (1..)
            .map(|c| 50 * c)
            .find(|&l| l + l / 50 * 49 >= n)
            .unwrap()
    } else {
        n
    };
    for i in 0..n {
        let (layer, k) = if i < lower_count {
            (0, i)
        } else {
            (1, i - lower_count)
        };
        // 49 grooves per row of 50 lower rods
        let per_column = if layer == 0 { 50 } else { 49 };
        let (row, col) = (k % per_column, k / per_column);
        let (y, z) = match layer {
            0 => (row as f64 * pitch, R - sink),
            _ => ((row as f64 + 0.5) * pitch, upper),
        };
        let c = Vector::new(col as f64 * (L + 2.0 * R + 1e-3), y, z);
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

/// The bodies of `w` in a rapier world without colliders (mass properties given directly),
/// at the same step and parameters.
fn limit(w: &RodWorld) -> PhysicsWorld {
    let mut p = PhysicsWorld::new();
    p.gravity = w.physics.gravity;
    p.integration_parameters = w.physics.integration_parameters;
    for (h, shape, mat) in w.dem.rods() {
        let rb = &w.physics.bodies[h.body];
        let density = w.dem.materials()[mat].density;
        let (ix, iz) = shape.principal_inertia(density);
        let mprops = rapier3d_f64::parry::mass_properties::MassProperties::new(
            Vector::ZERO,
            shape.mass(density),
            Vector::new(ix, ix, iz),
        );
        p.bodies.insert(
            RigidBodyBuilder::dynamic()
                .pose(*rb.position())
                .linvel(rb.linvel())
                .angvel(rb.angvel())
                .additional_mass_properties(mprops)
                .gyroscopic_forces_enabled(true)
                .can_sleep(false),
        );
    }
    p
}

/// One measurement: seconds per step, the DEM stage and rapier's step (s), contacts per step.
#[derive(Clone, Copy)]
struct Timing {
    step: f64,
    dem: f64,
    rapier: f64,
    contacts: f64,
}

fn time_dem(w: &mut RodWorld, steps: usize) -> Timing {
    let (mut t_dem, mut t_rapier, mut contacts) = (0.0, 0.0, 0usize);
    let start = Instant::now();
    for _ in 0..steps {
        let t0 = Instant::now();
        let p = &mut w.physics;
        w.dem.apply_forces(
            &p.integration_parameters,
            &mut p.bodies,
            &mut p.colliders,
            &p.narrow_phase,
        );
        let t1 = Instant::now();
        w.physics.step_with_events(&w.dem.hooks(), &());
        t_dem += (t1 - t0).as_secs_f64();
        t_rapier += t1.elapsed().as_secs_f64();
        contacts += w.dem.contacts().len();
    }
    let n = steps as f64;
    Timing {
        step: start.elapsed().as_secs_f64() / n,
        dem: t_dem / n,
        rapier: t_rapier / n,
        contacts: contacts as f64 / n,
    }
}

fn time_limit(p: &mut PhysicsWorld, steps: usize) -> f64 {
    let start = Instant::now();
    for _ in 0..steps {
        p.step();
    }
    start.elapsed().as_secs_f64() / steps as f64
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Exits with `message` on standard error (status 2).
fn fail(message: &str) -> ! {
    eprintln!("bench: {message}");
    std::process::exit(2)
}

/// The count given for `what`, or an error naming it and what was given instead.
fn count(what: &str, text: Option<&String>) -> usize {
    match text.map(|t| t.parse()) {
        Some(Ok(v)) => v,
        _ => fail(&format!("{what} wants a whole number, not {}", shown(text))),
    }
}

/// An argument as an error message quotes it, or "nothing" where it is missing.
fn shown(text: Option<&String>) -> String {
    text.map_or("nothing".into(), |t| format!("{t:?}"))
}

fn main() {
    // `--coulomb` anywhere: every pair with eq 7's Coulomb friction; the rest is read without it
    let (coulomb, argv): (Vec<String>, Vec<String>) =
        std::env::args().skip(1).partition(|a| a == "--coulomb");
    if !coulomb.is_empty() {
        TANGENTIAL.set(TangentialModel::Coulomb).unwrap();
    }
    // `--no-records` anywhere: the DEM keeps no per-contact records
    let (no_records, argv): (Vec<String>, Vec<String>) =
        argv.into_iter().partition(|a| a == "--no-records");
    RECORDS.set(no_records.is_empty()).unwrap();
    let mut reps = 3;
    let mut narrow_phase = false;
    let mut sizes = Vec::new();
    if argv.first().map(String::as_str) == Some("--profile") {
        // `--profile gas|bed|packed|rest N STEPS [limit|rapier|writes|disable|speeds]`: one scene
        // stepped, for a profiler
        let mut a: Vec<String> = argv[1..].to_vec();
        // `--warm W`: W full steps before the timing, for a window that starts later
        let warm = match a.iter().position(|s| s == "--warm") {
            Some(k) => {
                let w = count("--warm", a.get(k + 1));
                a.drain(k..k + 2);
                w
            }
            None => 0,
        };
        // `--chunk K`: also the fastest K-step stretch of the timing, for a shared machine whose
        // speed changes within a run (K divides STEPS)
        let chunk = match a.iter().position(|s| s == "--chunk") {
            Some(k) => {
                let c = count("--chunk", a.get(k + 1));
                a.drain(k..k + 2);
                Some(c)
            }
            None => None,
        };
        let (n, steps) = (count("N", a.get(1)), count("STEPS", a.get(2)));
        if let Some(c) = chunk.filter(|&c| c == 0 || steps % c != 0) {
            fail(&format!("--chunk {c} does not divide STEPS = {steps}"));
        }
        let mode = a.get(3).map(String::as_str);
        let modes = ["limit", "disable", "rapier", "writes", "speeds"];
        if mode.is_some_and(|m| !modes.contains(&m)) || a.len() > 4 {
            fail(&format!(
                "unknown arguments {:?} after STEPS (one of {modes:?})",
                &a[3..]
            ));
        }
        let mut w = match a.first().map(String::as_str) {
            Some("gas") => gas(n, false),
            Some("bed") => first_stage_bed(n, false),
            Some("rest") => bed(n, false, false),
            Some("packed") => bed(n, false, true),
            _ => fail(&format!(
                "unknown scene {} (gas, bed, packed or rest)",
                shown(a.first())
            )),
        };
        for _ in 0..warm {
            w.step();
        }
        if mode == Some("limit") {
            let mut p = limit(&w);
            println!("{} µs/step (limit)", time_limit(&mut p, steps) * 1e6);
            return;
        }
        if mode == Some("disable") {
            let handles: Vec<_> = w.dem.rods().map(|r| r.0.collider).collect();
            for h in handles {
                w.physics.colliders[h].set_enabled(false);
            }
        }
        if mode == Some("rapier") {
            // rapier's step alone in the DEM's world (colliders, proxies and all), after a few
            // full steps: against `limit`, what the rods' colliders cost rapier; against the
            // rapier column of a full run, what the DEM stage between its steps costs it
            for _ in 0..10 {
                w.step();
            }
            let start = Instant::now();
            for _ in 0..steps {
                w.physics.step_with_events(&w.dem.hooks(), &());
            }
            let per_step = start.elapsed().as_secs_f64() / steps as f64;
            println!("{} µs/step (rapier alone, DEM world)", per_step * 1e6);
            return;
        }
        if mode == Some("writes") {
            // rapier's step with the DEM's force writes alone: every rod's force rewritten
            // (unchanged) through `get_mut`, as the stage does, which marks the body modified;
            // against `rapier`, what rapier's change tracking costs a step
            for _ in 0..10 {
                w.step();
            }
            let handles: Vec<_> = w.dem.rods().map(|r| r.0.body).collect();
            let (mut t_writes, mut t_rapier) = (0.0, 0.0);
            for _ in 0..steps {
                let t0 = Instant::now();
                for h in &handles {
                    let rb = w.physics.bodies.get_mut(*h).unwrap();
                    let (f, t) = (rb.user_force(), rb.user_torque());
                    rb.reset_forces(false);
                    rb.reset_torques(false);
                    rb.add_force(f, false);
                    rb.add_torque(t, false);
                }
                let t1 = Instant::now();
                w.physics.step_with_events(&w.dem.hooks(), &());
                t_writes += (t1 - t0).as_secs_f64();
                t_rapier += t1.elapsed().as_secs_f64();
            }
            let n = steps as f64;
            println!(
                "{} µs/step (rapier's step after force writes; the writes {} µs)",
                t_rapier / n * 1e6,
                t_writes / n * 1e6
            );
            return;
        }
        if mode == Some("speeds") {
            for k in 0..steps {
                w.step();
                if k % (steps / 10).max(1) == 0 {
                    let (i, v) = w
                        .dem
                        .rods()
                        .enumerate()
                        .map(|(i, r)| (i, w.physics.bodies[r.0.body].linvel().length()))
                        .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
                    let p = w.physics.bodies[w.dem.rods().nth(i).unwrap().0.body].translation();
                    println!(
                        "step {k}: fastest rod {i} at {v:.3e} m/s, at {p:?}; {} contacts",
                        w.contacts().len()
                    );
                }
            }
            return;
        }
        if let Some(c) = chunk {
            let best = (0..steps / c)
                .map(|_| time_dem(&mut w, c).step)
                .fold(f64::INFINITY, f64::min);
            println!(
                "{} µs/step (the fastest of {} chunks of {c} steps)",
                best * 1e6,
                steps / c
            );
            return;
        }
        let t = time_dem(&mut w, steps);
        println!("{} µs/step (DEM {} µs)", t.step * 1e6, t.dem * 1e6);
        return;
    }
    let mut parallel = false;
    let mut args = argv.into_iter();
    while let Some(a) = args.next() {
        match a.as_str() {
            "--reps" => reps = count("--reps", args.next().as_ref()),
            "--narrow-phase" => narrow_phase = true,
            "--parallel" => parallel = true,
            s => match s.parse() {
                Ok(n) => sizes.push(n),
                Err(_) => fail(&format!(
                    "unknown argument {s:?} (sizes, --reps N, --narrow-phase, --parallel, --coulomb, --no-records)"
                )),
            },
        }
    }
    if sizes.is_empty() {
        sizes = vec![1000, 10_000, 50_000, 100_000];
    }
    if parallel {
        return parallel_table(&sizes, reps);
    }
    println!(
        "candidates: {}; {reps} repetitions, interleaved; median (min-max) of rod-steps per second\n",
        if narrow_phase { "narrow phase (hooks)" } else { "neighbour list" }
    );
    println!("| scene | rods | rod-steps/s | DEM stage µs/step | rapier step µs/step | contacts/step | list builds | limit rod-steps/s | ratio to limit |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for &n in &sizes {
        let mut worlds = [
            gas(n, narrow_phase),
            first_stage_bed(n, narrow_phase),
            bed(n, narrow_phase, true),
        ];
        let mut limits: Vec<PhysicsWorld> = worlds.iter().map(limit).collect();
        // warm up: the first steps build lists and settle the bed
        for w in worlds.iter_mut() {
            for _ in 0..100 {
                w.step();
            }
        }
        let steps = (3_000_000 / n).clamp(30, 3000);
        let mut results: Vec<Vec<(Timing, f64)>> = vec![Vec::new(); worlds.len()];
        for _ in 0..reps {
            for (k, w) in worlds.iter_mut().enumerate() {
                let t = time_dem(w, steps);
                let l = time_limit(&mut limits[k], steps);
                results[k].push((t, l));
            }
        }
        for (k, name) in ["gas", "bed", "packed"].iter().enumerate() {
            let r = &results[k];
            let rate: Vec<f64> = r.iter().map(|(t, _)| n as f64 / t.step).collect();
            let limit_rate: Vec<f64> = r.iter().map(|(_, l)| n as f64 / l).collect();
            let ratio: Vec<f64> = r.iter().map(|(t, l)| l / t.step).collect();
            let (lo, hi) = rate
                .iter()
                .fold((f64::INFINITY, 0.0f64), |a, &x| (a.0.min(x), a.1.max(x)));
            println!(
                "| {name} | {n} | {:.2} M ({:.2}-{:.2}) | {:.1} | {:.1} | {:.1} | {} | {:.2} M | {:.2} ({:.2}-{:.2}) |",
                median(rate.clone()) * 1e-6,
                lo * 1e-6,
                hi * 1e-6,
                median(r.iter().map(|(t, _)| t.dem).collect()) * 1e6,
                median(r.iter().map(|(t, _)| t.rapier).collect()) * 1e6,
                median(r.iter().map(|(t, _)| t.contacts).collect()),
                worlds[k].dem.list_builds(),
                median(limit_rate) * 1e-6,
                median(ratio.clone()),
                ratio.iter().copied().fold(f64::INFINITY, f64::min),
                ratio.iter().copied().fold(0.0, f64::max),
            );
        }
    }
}

/// The contact stage serial against parallel on the same worlds, interleaved: DEM stage time
/// per step and the whole step.
fn parallel_table(sizes: &[usize], reps: usize) {
    println!(
        "threads: {}; {reps} repetitions, interleaved; medians\n",
        rayon::current_num_threads()
    );
    println!("| scene | rods | pairs listed | DEM stage serial µs/step | parallel µs/step | stage speed-up | step speed-up |");
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for &n in sizes {
        for (name, mut w) in [("gas", gas(n, false)), ("packed", bed(n, false, true))] {
            for _ in 0..100 {
                w.step();
            }
            let steps = (3_000_000 / n).clamp(30, 3000);
            let (mut serial, mut parallel) = (Vec::new(), Vec::new());
            for _ in 0..reps {
                w.dem.set_parallel_pairs(usize::MAX);
                serial.push(time_dem(&mut w, steps));
                w.dem.set_parallel_pairs(0);
                parallel.push(time_dem(&mut w, steps));
            }
            let med = |v: &[Timing], f: fn(&Timing) -> f64| median(v.iter().map(f).collect());
            let (ds, dp) = (med(&serial, |t| t.dem), med(&parallel, |t| t.dem));
            let (ss, sp) = (med(&serial, |t| t.step), med(&parallel, |t| t.step));
            println!(
                "| {name} | {n} | {} | {:.1} | {:.1} | {:.2} | {:.2} |",
                w.dem.neighbor_pairs(),
                ds * 1e6,
                dp * 1e6,
                ds / dp,
                ss / sp
            );
        }
    }
}
