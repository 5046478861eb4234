//! Benchmark of insertion and measurement: 100 000 rods of L/D = 2 at volume fraction 0.1
//! by random sequential addition in a box, then inserted into a world, then measured over a
//! region that cuts many of them. Prints figures; run with
//! `cargo run --release --example insert_bench`.

use rapier_rods::app::insert::InsertSpec;
use rapier_rods::app::measure::{nematic_order, rod_states, volume_fraction};
use rapier_rods::app::region::Region;
use rapier_rods::prelude::*;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (r, n) = (1e-3, 100_000usize);
    let l = 4.0 * r; // L/D = 2
    let phi = 0.1;
    let volume = n as f64 * RodShape::new(r, l)?.volume() / phi;
    let side = volume.cbrt();
    let spec: InsertSpec = serde_json::from_value(serde_json::json!({
        "region": { "box": { "min": [0.0, 0.0, 0.0], "max": [side, side, side] } },
        "volume_fraction": phi,
        "rods": { "radius": r, "length": l, "material": "brass" },
        "seed": 1
    }))?;
    let materials = MaterialSet::paper();
    let insertion = spec.resolve(&materials, "insert")?;

    let t = Instant::now();
    let rods = insertion.generate(&[], &[])?;
    let generate = t.elapsed().as_secs_f64();
    println!(
        "generate: {} rods (L/D = 2, target volume fraction {phi}) in a box of side {:.4} m: {:.3} s ({:.2} µs per rod)",
        rods.len(),
        side,
        generate,
        generate / rods.len() as f64 * 1e6
    );

    let mut world = RodWorld::new(materials);
    let t = Instant::now();
    for (b, _) in rods {
        world.insert_rod(b)?;
    }
    println!("insert into RodWorld: {:.3} s", t.elapsed().as_secs_f64());

    let states = rod_states(&world);
    let whole = insertion.region;
    let t = Instant::now();
    let (phi_all, _) = volume_fraction(&states, &whole);
    println!(
        "volume fraction, whole box: {phi_all:.6} (every rod inside: closed form) in {:.3} s",
        t.elapsed().as_secs_f64()
    );
    // a box and a cylinder whose faces cut thousands of rods
    let h = 0.5 * side;
    let cut_box = Region::Box {
        min: [0.5 * h - 1e-4, 0.3 * h, 0.2 * h],
        max: [1.5 * h, 1.7 * h, 1.6 * h],
    };
    let cylinder = Region::Cylinder {
        base: [h, h, 0.2 * h],
        axis: [0.2, 0.1, 1.0],
        radius: 0.6 * h,
        height: 1.4 * h,
    }
    .checked("cylinder")?;
    for (name, region) in [("box", cut_box), ("cylinder", cylinder)] {
        let cut = states
            .iter()
            .filter(|s| {
                !region.contains_rod(&s.axis, 0.0)
                    && region.depth(s.axis.center) > -(s.axis.half_length + s.axis.radius)
            })
            .count();
        let t = Instant::now();
        let (f, _) = volume_fraction(&states, &region);
        let dt = t.elapsed().as_secs_f64();
        println!(
            "volume fraction, {name} region: {f:.6} with {cut} rods cut by its boundary: {dt:.3} s ({:.1} µs per cut rod)",
            dt / cut.max(1) as f64 * 1e6
        );
    }
    let t = Instant::now();
    let order = nematic_order(&states, &whole).ok_or("no rods")?;
    println!(
        "nematic S2 = {:.5} (isotropic: ~1/sqrt(N) = {:.5}) in {:.3} s",
        order.s2,
        1.0 / (states.len() as f64).sqrt(),
        t.elapsed().as_secs_f64()
    );
    Ok(())
}
