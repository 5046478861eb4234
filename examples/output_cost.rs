//! What writing costs (issue 12), printed as figures:
//!
//! 1. The paper-law chute (brass, arrangement A, 0.6 s) with a trajectory row every 0.1 ms
//!    and a VTK frame every 1 ms, against the same run writing nothing; runs interleaved
//!    (without, with, without, ...) and repeated, the ratio of each pair and their median.
//! 2. 12 000 VTK frames of the six rods written through [`VtkSeries`] (each frame as legacy
//!    `.vtk` and XML `.vtp`, then the collections), in seconds.
//!
//! `cargo run --release --example output_cost [REPEATS] [DURATION_S]` (default 3, 0.6).

use rapier_rods::app::output::{RodPose, VtkSeries};
use rapier_rods::app::run::{run_scene, RunOptions};
use rapier_rods::app::scene::Scene;
use std::path::Path;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let repeats: usize = args.get(1).map_or(Ok(3), |a| a.parse())?;
    let duration: f64 = args.get(2).map_or(Ok(0.6), |a| a.parse())?;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut scene = Scene::load(&root.join("scenes/chute_brass_a.json"))?;
    scene.output.sample_interval = 1e-4;
    scene.output.vtk_interval = 1e-3;
    let out = std::env::temp_dir().join(format!("rapier-rods-output-cost-{}", std::process::id()));
    let run = |dir: Option<&Path>| -> Result<(f64, u64), Box<dyn std::error::Error>> {
        let started = Instant::now();
        let result = run_scene(
            &scene,
            &RunOptions {
                out_dir: dir.map(Path::to_path_buf),
                duration: Some(duration),
                force: true,
                ..RunOptions::default()
            },
        )?;
        Ok((started.elapsed().as_secs_f64(), result.summary.steps))
    };
    println!("chute_brass_a, {duration} s, trajectory every 0.1 ms, VTK every 1 ms");
    let mut ratios = Vec::new();
    for k in 0..repeats {
        let (bare, steps) = run(None)?;
        let (with, _) = run(Some(&out))?;
        let ratio = with / bare;
        ratios.push(ratio);
        println!("  pair {k}: no outputs {bare:.2} s, with outputs {with:.2} s ({steps} steps): ratio {ratio:.3}");
    }
    let rows = std::fs::read_to_string(out.join("trajectory.csv"))?
        .lines()
        .count()
        - 1;
    let frames = std::fs::read_dir(out.join("vtk"))?.count();
    ratios.sort_by(f64::total_cmp);
    println!(
        "  median ratio {:.3} (trajectory rows {rows}, files in vtk/ {frames})",
        ratios[ratios.len() / 2]
    );

    let dir = out.join("frames");
    let _ = std::fs::remove_dir_all(&dir);
    let rods: Vec<RodPose> = (0..6)
        .map(|i| RodPose {
            fixed: i >= 4,
            velocity: [0.3, 0.0, -0.01 * i as f64],
            contacts: 1,
            ..RodPose::at_rest(
                [0.05 * i as f64, 0.02, 1.98e-3],
                [1.0, 0.1, 0.0],
                0.05852,
                1.98e-3,
            )
        })
        .collect();
    let started = Instant::now();
    let mut series = VtkSeries::create(&dir)?;
    for k in 0..12_000 {
        let mut frame = rods.clone();
        for r in &mut frame {
            r.center[0] += 1e-5 * k as f64;
        }
        series.write_frame(k as f64 * 5e-5, &frame)?;
    }
    series.write_collections()?;
    let seconds = started.elapsed().as_secs_f64();
    let bytes: u64 = std::fs::read_dir(&dir)?
        .map(|e| {
            e.map(|e| e.metadata().map(|m| m.len()).unwrap_or(0))
                .unwrap_or(0)
        })
        .sum();
    println!(
        "12 000 VTK frames of 6 rods (.vtk + .vtp, then rods.pvd and rods.vtk.series): {seconds:.2} s, {:.1} MB",
        bytes as f64 / 1e6
    );
    let _ = std::fs::remove_dir_all(&out);
    Ok(())
}
