//! The automatic step of a polydisperse set (more kinds of rod than are timed one by one) is
//! judged on the corners of each material's (radius, length) range; it must be no longer than
//! the shortest contact of any actual pair, found here by timing every pair of rods (and every
//! rod on the wall) in a world of its own, and not much shorter.

use rapier_rods::prelude::*;
use rapier_rods::timestep::{pattern_laws, BodyKind, PairTiming, DEFAULT_IMPACT_SPEED};
use rapier_rods::{PatternLaw, MAX_TIMED_KINDS};

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn world_of(rods: &[(f64, f64, &str)]) -> RodWorld {
    let mut world = RodWorld::new(MaterialSet::paper());
    let abs = world.dem.materials().id("abs").unwrap();
    world
        .insert_wall(WallBuilder::plane(Vector::ZERO, Vector::Z, abs))
        .unwrap();
    for (k, &(r, l, m)) in rods.iter().enumerate() {
        let mat = world.dem.materials().id(m).unwrap();
        world
            .insert_rod(RodBuilder::new(r, l, mat).translation(Vector::new(
                0.1 * k as f64,
                0.0,
                0.05,
            )))
            .unwrap();
    }
    world
}

/// The shortest contact time (s) of rod `a` against rod `b` (or the wall), straight from
/// the pattern laws of that one pair.
fn pair_time(world: &RodWorld, a: (f64, f64, &str), b: Option<(f64, f64, &str)>) -> f64 {
    let kind = |(r, l, m): (f64, f64, &str)| {
        let id = world.dem.materials().id(m).unwrap();
        let density = world.dem.materials()[id].density;
        (
            BodyKind::rod(RodShape::new(r, l).unwrap(), density, false),
            id,
        )
    };
    let (rod, m1) = kind(a);
    let (other, m2) = match b {
        Some(b) => {
            let (k, m) = kind(b);
            (Some(k), m)
        }
        None => (None, world.dem.materials().id("abs").unwrap()),
    };
    let settings = world.dem.settings();
    let timing = PairTiming {
        constants: world.dem.pair_constants(m1, m2),
        line_law: settings.line_law,
        junctions: settings.junctions,
        impact_speed: DEFAULT_IMPACT_SPEED,
    };
    pattern_laws(rod, other, &timing)
        .iter()
        .map(PatternLaw::shortest_time)
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn a_polydisperse_step_bounds_every_pair() {
    let mut rng = Rng(77);
    let rods: Vec<(f64, f64, &str)> = (0..MAX_TIMED_KINDS + 20)
        .map(|k| {
            let r = 5e-4 + 1.5e-3 * rng.next();
            let l = 2e-2 * rng.next();
            (r, l, if k % 3 == 0 { "acrylic" } else { "brass" })
        })
        .collect();
    let world = world_of(&rods);
    let report = world.time_step_report();
    let mut shortest = f64::INFINITY;
    for i in 0..rods.len() {
        shortest = shortest.min(pair_time(&world, rods[i], None));
        for j in i + 1..rods.len() {
            shortest = shortest.min(pair_time(&world, rods[i], Some(rods[j])));
        }
    }
    println!(
        "corners: {:e} s, shortest actual pair: {shortest:e} s",
        report.shortest_contact
    );
    assert!(report.shortest_contact <= shortest, "{report:?}");
    assert!(report.shortest_contact > 0.5 * shortest, "{report:?}");
    // and a monodisperse world is timed on its one kind exactly
    let one = world_of(&rods[..1]);
    let exact = pair_time(&one, rods[0], None).min(pair_time(&one, rods[0], Some(rods[0])));
    let two = world_of(&[rods[0], rods[0]])
        .time_step_report()
        .shortest_contact;
    assert_eq!(two, exact);
}
