//! The paper's experiment (section 4): six rods on a 30° ABS chute, two of them fixed, brass
//! and acrylic, under the paper's contact laws and under stock rapier. Writes
//! `out/chute/<scene>_<law>/` (trajectory, contacts, summary, pictures, VTK) and the
//! side-by-side pictures and table in `out/chute/`.
//!
//! `cargo run --release --example chute [-- SCENE.json ...]` (default: arrangement A, brass
//! and acrylic).

use rapier_rods::run::{run_scene, write_comparison, LabelledRun, RunOptions};
use rapier_rods::scene::Scene;
use rapier_rods::ContactModel;
use std::path::{Path, PathBuf};

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let args: Vec<PathBuf> = std::env::args().skip(1).map(PathBuf::from).collect();
    let scenes = if args.is_empty() {
        vec![
            root.join("scenes/chute_brass_a.json"),
            root.join("scenes/chute_acrylic_a.json"),
        ]
    } else {
        args
    };
    let out = root.join("out/chute");
    let started = std::time::Instant::now();
    let mut runs = Vec::new();
    for path in &scenes {
        let scene = Scene::load(path)?;
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("scene");
        let stem = stem.strip_prefix("chute_").unwrap_or(stem);
        for (model, law) in [
            (ContactModel::Paper, "paper"),
            (ContactModel::Rapier, "rapier"),
        ] {
            let dir = out.join(format!("{stem}_{law}"));
            let options = RunOptions {
                model,
                out_dir: Some(dir.clone()),
                progress: true,
                duration: None,
            };
            let result = run_scene(&scene, &options)?;
            let s = &result.summary;
            println!(
                "{stem:>10} {law:>6}: {} steps of {:.2e} s, {:.2} s wall, {:.2} s per simulated s -> {}",
                s.steps,
                s.time_step,
                s.wall_time_s,
                s.wall_time_per_simulated_second,
                dir.display()
            );
            for w in &s.warnings {
                println!("  warning: {w}");
            }
            runs.push(LabelledRun {
                label: format!("{stem}/{law}"),
                run: result,
            });
        }
    }
    let written = write_comparison(&out, &runs)?;
    println!("\npictures and table:");
    for p in &written {
        println!("  {}", p.display());
    }
    for r in &runs {
        let dir = out.join(r.label.replace('/', "_"));
        println!("  {}/x_history.png, snapshots.png", dir.display());
    }
    println!("\ntotal wall time {:.1} s", started.elapsed().as_secs_f64());
    Ok(())
}
