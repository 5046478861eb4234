//! The paper's experiment (section 4): six rods on a 30° ABS chute, two of them fixed, brass
//! and acrylic, under the paper's contact laws and under stock rapier. Writes
//! `out/chute/<scene>_<law>/` (trajectory, contacts, summary, pictures, VTK) and the
//! side-by-side pictures and table in `out/chute/`.
//!
//! `cargo run --release --example chute [-- SCENE.json ...]` (default: arrangement A, brass
//! and acrylic).

use rapier_rods::app::run::{run_scene, write_comparison, LabelledRun, RunOptions};
use rapier_rods::app::scene::Scene;
use rapier_rods::ContactModel;
use std::path::{Path, PathBuf};

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run_both_laws(
    path: &Path,
    out: &Path,
    group: indicatif::MultiProgress,
) -> Result<Vec<LabelledRun>, Box<dyn std::error::Error>> {
    let scene = Scene::load(path)?;
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("scene");
    let stem = stem.strip_prefix("chute_").unwrap_or(stem);
    let mut runs = Vec::new();
    for (model, law) in [
        (ContactModel::Paper, "paper"),
        (ContactModel::Rapier, "rapier"),
    ] {
        let options = RunOptions {
            model,
            out_dir: Some(out.join(format!("{stem}_{law}"))),
            progress: true,
            progress_group: Some(group.clone()),
            duration: None,
            label: Some(format!("{stem} ({law})")),
            force: true,
            ..RunOptions::default()
        };
        runs.push(LabelledRun {
            label: format!("{stem}/{law}"),
            run: run_scene(&scene, &options)?,
        });
    }
    Ok(runs)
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
    let group = indicatif::MultiProgress::new();
    // One thread per scene (the machine has two cores); each runs both laws.
    let per_scene: Vec<Result<Vec<LabelledRun>, String>> = std::thread::scope(|s| {
        let handles: Vec<_> = scenes
            .iter()
            .map(|path| {
                let (out, group) = (&out, group.clone());
                s.spawn(move || run_both_laws(path, out, group).map_err(|e| e.to_string()))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err("a run panicked".to_string()))
            })
            .collect()
    });
    let mut runs = Vec::new();
    for r in per_scene {
        runs.extend(r?);
    }
    for r in &runs {
        let s = &r.run.summary;
        println!(
            "{:>17}: {:>8} steps of {:.2e} s, {:7.3} s wall, {:7.3} s per simulated s",
            r.label, s.steps, s.time_step, s.wall_time_s, s.wall_time_per_simulated_second
        );
        for w in &s.warnings {
            println!("  warning: {w}");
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
