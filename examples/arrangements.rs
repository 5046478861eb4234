//! Draws the initial arrangements of the shipped chute scenes, seen from above, into
//! `scenes/arrangements.png` (the picture `scenes/README.md` shows).
//!
//! `cargo run --release --example arrangements`

use rapier_rods::app::output::{plot_snapshots, RodOutline};
use rapier_rods::app::scene::Scene;
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut panels = Vec::new();
    let mut extent = ((0.0, 0.6), (-0.15, 0.15));
    for name in ["a", "b", "c"] {
        let scene = Scene::load(&root.join(format!("scenes/chute_brass_{name}.json")))?;
        let built = scene.build()?;
        if let Some(c) = built.chute {
            extent = ((0.0, c.length), (-0.5 * c.width, 0.5 * c.width));
        }
        let rods: Vec<RodOutline> = built
            .rods
            .iter()
            .zip(&built.fixed)
            .map(|(h, &fixed)| {
                let rb = built.world.rod_body(*h);
                let axis = *rb.rotation() * rapier_rods::prelude::Vector::Z;
                let (_, shape, _) = built.world.dem.rods().nth(h.index).expect("rod");
                RodOutline {
                    center: [rb.translation().x, rb.translation().y],
                    axis: [axis.x, axis.y],
                    half_length: 0.5 * shape.length,
                    radius: shape.radius,
                    fixed,
                }
            })
            .collect();
        panels.push((0.0, rods));
    }
    let path = root.join("scenes/arrangements.png");
    plot_snapshots(
        &path,
        "chute arrangements A, B, C at t = 0 (x down the 30° slope; fixed gate in grey)",
        extent.0,
        extent.1,
        &panels,
    )?;
    println!("{}", path.display());
    Ok(())
}
