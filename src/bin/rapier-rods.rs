//! The rapier-rods command line: run a scene, compare scenes and contact laws, print the laws,
//! replay a run in the browser, run sweeps (ensembles of variants of a scene) and calibrate
//! parameters against measurements.

use clap::{Parser, Subcommand, ValueEnum};
use rapier_rods::app::run::{
    check_run, resume_run, run_scene, signal, write_comparison, LabelledRun, RunOptions, RunResult,
    RunStatus,
};
use rapier_rods::app::scene::Scene;
use rapier_rods::app::sweep::{self, runner, Mode, SweepError, SweepOptions};
use rapier_rods::app::viewer::{self, ViewerOptions, MAX_DATA_BYTES_LIMIT};
use rapier_rods::{ContactModel, RodWorld, TimeStepReport};
use serde_json::{json, Map, Value};
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(
    name = "rapier-rods",
    version,
    about = "DEM of rod-like particles on rapier (Saeki & Arai's contact laws)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
enum Law {
    /// The paper's compliant contact laws.
    Paper,
    /// Rapier's own constraint contacts.
    Rapier,
}

impl From<Law> for ContactModel {
    fn from(l: Law) -> Self {
        match l {
            Law::Paper => ContactModel::Paper,
            Law::Rapier => ContactModel::Rapier,
        }
    }
}

#[derive(Subcommand)]
enum Command {
    /// Runs a scene and writes trajectory, contacts, summary, pictures and VTK files.
    Run {
        /// The scene file (JSON).
        scene: PathBuf,
        /// Which contacts act.
        #[arg(long, value_enum, default_value = "paper")]
        law: Law,
        /// Output folder (default: out/<scene file name>_<law>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Simulated time (s), instead of the scene's duration.
        #[arg(long, allow_negative_numbers = true)]
        duration: Option<f64>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Write a checkpoint (OUT/checkpoint.json) every T simulated seconds and at the end;
        /// `rapier-rods resume OUT/checkpoint.json` continues the run.
        #[arg(long, value_name = "T", allow_negative_numbers = true)]
        checkpoint_every: Option<f64>,
        /// Delete an earlier run's files in the output folder instead of refusing it.
        #[arg(long)]
        force: bool,
        /// The most steps the run may take (default: the scene's guards.max_steps, 1e9).
        #[arg(long, value_name = "N", allow_negative_numbers = true)]
        max_steps: Option<f64>,
        /// Stop after N steps (a quick check of a scene), as if the duration were reached.
        #[arg(long, value_name = "N")]
        steps: Option<u64>,
    },
    /// Continues a run from its checkpoint, in the checkpoint's folder: the files come out as
    /// those of the unbroken run.
    Resume {
        /// The checkpoint (OUT/checkpoint.json).
        checkpoint: PathBuf,
        /// Simulated time to reach (s; default: the run's duration, or its --steps).
        #[arg(long, allow_negative_numbers = true)]
        duration: Option<f64>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Runs scenes under both laws, side by side: pictures and a table.
    Compare {
        /// The scene files (JSON).
        #[arg(required = true)]
        scenes: Vec<PathBuf>,
        /// Output folder.
        #[arg(long, default_value = "out/compare")]
        out: PathBuf,
        /// Simulated time (s), instead of each scene's duration.
        #[arg(long, allow_negative_numbers = true)]
        duration: Option<f64>,
        /// Delete earlier runs' files in the run folders instead of refusing them.
        #[arg(long)]
        force: bool,
    },
    /// Writes OUT_DIR/viewer.html: a 3D replay of a run (rods, walls, play/pause, time slider,
    /// orbit camera) that opens in a browser with no network.
    View {
        /// The output folder of `rapier-rods run` (needs geometry.json and trajectory.csv).
        out_dir: PathBuf,
        /// Largest size of the frame data in the page (MiB, before base64); above it every
        /// k-th frame is kept.
        #[arg(long, default_value_t = 32, value_parser = clap::value_parser!(u32).range(1..=(MAX_DATA_BYTES_LIMIT >> 20) as i64))]
        max_mib: u32,
    },
    /// Runs a sweep: expands SWEEP.json into one folder per variant under DIR/variants, runs
    /// the unfinished ones (each in its own process) and writes DIR/manifest.csv. A rerun skips
    /// the finished variants. See docs/sweeps.md.
    Sweep {
        /// The sweep file (JSON).
        sweep: PathBuf,
        /// The sweep folder.
        #[arg(long)]
        out: PathBuf,
        /// Variants run at once (default: the number of cores).
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
        jobs: Option<u32>,
        /// Run the variants that failed before again (by default they stay failed).
        #[arg(long)]
        retry_failed: bool,
        /// Only make the folders and DIR/pending.txt (the variant folders to run), run nothing.
        #[arg(long, conflicts_with = "collect")]
        prepare: bool,
        /// Only build the manifest from the folders, run nothing.
        #[arg(long)]
        collect: bool,
        /// No line per variant.
        #[arg(long)]
        quiet: bool,
    },
    /// Runs one prepared variant of a sweep (a folder DIR/variants/ID) and writes its
    /// completion marker: what a HyperQueue task runs.
    Variant {
        /// The variant's folder.
        dir: PathBuf,
    },
    /// Fits scene parameters (e.g. friction and restitution of chosen pairs) within bounds to a
    /// measured CSV of rod positions over time, by least squares over ensembles of runs; writes
    /// the fitted values, their uncertainty and plots. See docs/sweeps.md.
    Calibrate {
        /// The calibration file (JSON).
        calibration: PathBuf,
        /// Output folder (default: out/<calibration file name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Runs at once (default: the number of cores).
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
        jobs: Option<u32>,
        /// No progress lines.
        #[arg(long)]
        quiet: bool,
    },
    /// Prints each applicable pattern's law, stiffness, damping and contact duration for every
    /// pair of materials that can touch in the scene, and the time step chosen.
    Laws {
        /// The scene file (JSON).
        scene: PathBuf,
        /// One JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
}

fn main() {
    let cli = Cli::parse();
    match execute(cli.command) {
        Ok(0) => {}
        Ok(code) => std::process::exit(code),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}

/// Prints a run's line; the exit code: 0, or 128 + the signal that stopped it (130 for
/// SIGINT, 143 for SIGTERM).
fn report(result: &RunResult, dir: &Path) -> i32 {
    let m = &result.summary;
    for w in &m.warnings {
        eprintln!("warning: {w}");
    }
    let stopped = match (m.status, m.signal.as_deref()) {
        (RunStatus::Interrupted, Some(name)) => format!(
            "interrupted by {name} at t = {} s; resume with: rapier-rods resume {}; ",
            m.duration,
            m.checkpoint
                .as_deref()
                .unwrap_or(Path::new("(no checkpoint)"))
                .display()
        ),
        _ => String::new(),
    };
    println!(
        "{stopped}{} steps of {:.3e} s in {:.2} s ({:.2} s per simulated s); energy {:.4e} -> {:.4e} J; files in {}",
        m.steps,
        m.time_step,
        m.wall_time_s,
        m.wall_time_per_simulated_second,
        m.energy_start,
        m.energy_end,
        dir.display()
    );
    match m.signal.as_deref() {
        Some("SIGINT") => 128 + signal::SIGINT,
        Some("SIGTERM") => 128 + signal::SIGTERM,
        Some(_) => 1,
        None => 0,
    }
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("scene")
        .to_string()
}

fn check_duration(duration: Option<f64>) -> Result<(), String> {
    match duration {
        Some(d) if !(d > 0.0 && d.is_finite()) => Err(format!(
            "--duration = {d}: must be a positive number of seconds"
        )),
        _ => Ok(()),
    }
}

/// Refuses two scenes of `compare` with one file name: their runs would share the folders
/// `OUT/<name>_paper` and `OUT/<name>_rapier` and the table's rows (the second would delete
/// the first with `--force`).
fn check_distinct_names(scenes: &[PathBuf]) -> Result<(), String> {
    let mut seen = std::collections::BTreeMap::new();
    for path in scenes {
        if let Some(first) = seen.insert(stem(path), path) {
            return Err(format!(
                "compare: {} and {} have the same name \"{}\": their runs would share a folder; \
                 rename one",
                first.display(),
                path.display(),
                stem(path)
            ));
        }
    }
    Ok(())
}

fn execute(command: Command) -> Result<i32, Box<dyn std::error::Error>> {
    match command {
        Command::Run {
            scene,
            law,
            out,
            duration,
            quiet,
            checkpoint_every,
            force,
            max_steps,
            steps,
        } => {
            check_duration(duration)?;
            let s = Scene::load(&scene)?;
            let law_name = match law {
                Law::Paper => "paper",
                Law::Rapier => "rapier",
            };
            let dir =
                out.unwrap_or_else(|| PathBuf::from(format!("out/{}_{law_name}", stem(&scene))));
            let result = run_scene(
                &s,
                &RunOptions {
                    model: law.into(),
                    out_dir: Some(dir.clone()),
                    progress: !quiet,
                    progress_group: None,
                    duration,
                    label: Some(format!("{} ({law_name})", stem(&scene))),
                    checkpoint_every,
                    force,
                    max_steps,
                    handle_signals: true,
                    steps,
                },
            )?;
            return Ok(report(&result, &dir));
        }
        Command::Resume {
            checkpoint,
            duration,
            quiet,
        } => {
            let result = resume_run(
                &checkpoint,
                duration,
                &RunOptions {
                    progress: !quiet,
                    handle_signals: true,
                    ..RunOptions::default()
                },
            )?;
            let dir = checkpoint.parent().unwrap_or(Path::new("."));
            return Ok(report(&result, dir));
        }
        Command::Compare {
            scenes,
            out,
            duration,
            force,
        } => {
            check_duration(duration)?;
            check_distinct_names(&scenes)?;
            let laws = [
                (ContactModel::Paper, "paper"),
                (ContactModel::Rapier, "rapier"),
            ];
            let options = |path: &Path, (model, name): (ContactModel, &str)| RunOptions {
                model,
                out_dir: Some(out.join(format!("{}_{name}", stem(path)))),
                progress: true,
                progress_group: None,
                duration,
                label: Some(format!("{} ({name})", stem(path))),
                force,
                ..RunOptions::default()
            };
            // every scene and run folder is checked before the first run, and an error names
            // its scene file: a bad second scene must not cost the first one's runs
            let mut loaded = Vec::new();
            for path in &scenes {
                let s = Scene::load(path)?;
                for law in laws {
                    check_run(&s, &options(path, law))
                        .map_err(|e| format!("{}: {e}", path.display()))?;
                }
                loaded.push((path, s));
            }
            let mut runs = Vec::new();
            for (path, s) in &loaded {
                for law in laws {
                    let run = run_scene(s, &options(path, law))
                        .map_err(|e| format!("{}: {e}", path.display()))?;
                    runs.push(LabelledRun {
                        label: format!("{}/{}", stem(path), law.1),
                        run,
                    });
                }
            }
            for p in write_comparison(&out, &runs)? {
                println!("{}", p.display());
            }
        }
        Command::View { out_dir, max_mib } => {
            let report = viewer::view(
                &out_dir,
                &ViewerOptions {
                    max_data_bytes: (max_mib as usize) << 20,
                },
            )?;
            if let Some(note) = &report.note {
                eprintln!("note: {note}");
            }
            println!(
                "{} ({} frames, {:.1} MiB); open it in a browser",
                report.path.display(),
                report.frames_kept,
                report.page_bytes as f64 / f64::from(1 << 20)
            );
        }
        Command::Sweep {
            sweep: file,
            out,
            jobs,
            retry_failed,
            prepare,
            collect,
            quiet,
        } => {
            let mode = match (prepare, collect) {
                (true, _) => Mode::Prepare,
                (_, true) => Mode::Collect,
                _ => Mode::Run,
            };
            let options = SweepOptions {
                mode,
                jobs: jobs.map_or_else(runner::default_jobs, |j| j as usize),
                retry_failed,
                progress: !quiet,
            };
            let report = sweep::sweep(&file, &out, options)?;
            match mode {
                Mode::Prepare => println!(
                    "{} variants in {}; {} to run, listed in {}",
                    report.total,
                    out.display(),
                    report.to_run.len(),
                    out.join(sweep::folder::PENDING).display()
                ),
                Mode::Collect | Mode::Run => println!(
                    "{} variants, {} run now, {} finished earlier; {}",
                    report.total,
                    if mode == Mode::Run {
                        report.to_run.len()
                    } else {
                        0
                    },
                    report.total - report.to_run.len(),
                    out.join(sweep::manifest::MANIFEST).display()
                ),
            }
        }
        Command::Variant { dir } => {
            let status = runner::run_variant(&dir)?;
            match status.error {
                None => println!("{}: done in {:.2} s", dir.display(), status.wall_time_s),
                Some(e) => {
                    return Err(Box::new(SweepError::Folder {
                        path: dir,
                        message: format!("the run failed: {e}"),
                    }))
                }
            }
        }
        Command::Calibrate {
            calibration,
            out,
            jobs,
            quiet,
        } => {
            let out = out.unwrap_or_else(|| PathBuf::from(format!("out/{}", stem(&calibration))));
            let jobs = jobs.map_or_else(runner::default_jobs, |j| j as usize);
            let done = rapier_rods::app::calibrate::calibrate(&calibration, &out, jobs, !quiet)?;
            for (p, (v, s)) in done
                .calibration
                .parameters
                .iter()
                .zip(done.fit.theta.iter().zip(&done.fit.sigma))
            {
                println!("{} = {v} ± {s} (1 sd)", p.name);
            }
            println!(
                "residual sd {:.3e} m over {} observations; {} runs, {} iterations{}; files in {}",
                done.fit.residual_sd,
                done.fit.observations,
                done.runs,
                done.fit.iterations,
                if done.fit.converged {
                    ""
                } else {
                    " (iteration limit reached)"
                },
                out.display()
            );
        }
        Command::Laws { scene, json } => {
            let s = Scene::load(&scene)?;
            let built = s.build()?;
            let report = built.world.time_step_report();
            if json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&laws_json(
                        &built.world,
                        &report,
                        built.time_step
                    ))?
                );
            } else {
                print_laws(&built.world, &report, built.time_step);
            }
        }
    }
    Ok(0)
}

fn pattern_json(law: &rapier_rods::PatternLaw) -> Value {
    let mut o = Map::new();
    let hertz = law.pattern.is_hertz();
    o.insert("law".into(), json!(if hertz { "hertz" } else { "linear" }));
    o.insert("k".into(), json!(law.k));
    o.insert("effective_mass".into(), json!(law.mass));
    if hertz {
        o.insert("alpha".into(), json!(law.damping));
    } else {
        o.insert("c".into(), json!(law.damping));
    }
    o.insert("contact_time".into(), json!(law.contact_time));
    // the springs' half periods count towards the step as the contact does
    o.insert("tangential_time".into(), json!(law.tangential_time));
    o.insert("rolling_time".into(), json!(law.rolling_time));
    if let Some(d) = law.inclined {
        let k_at: Map<String, Value> = d
            .k_at_deg
            .iter()
            .map(|(deg, k)| (format!("{deg:.0}"), json!(k)))
            .collect();
        o.insert("k_at_deg".into(), Value::Object(k_at));
        o.insert("switch_angle_deg".into(), json!(d.switch_angle_deg));
        o.insert("switch_overlap".into(), json!(d.switch_overlap));
    }
    Value::Object(o)
}

/// Why a material id of the world's own time-step report is one of its materials.
const REPORT_IDS: &str = "the time-step report names the world's own materials";

fn laws_json(world: &RodWorld, report: &TimeStepReport, time_step: f64) -> Value {
    let materials = world.dem.materials();
    let pairs: Vec<Value> = report
        .pairs
        .iter()
        .map(|p| {
            let (a, b) = (&materials[p.rod_material], &materials[p.other_material]);
            let restitution = materials
                .pair(p.rod_material, p.other_material)
                .expect(REPORT_IDS)
                .restitution;
            let patterns: Map<String, Value> = p
                .patterns
                .iter()
                .map(|l| {
                    let mut v = pattern_json(l);
                    v["restitution"] = json!(restitution);
                    (l.pattern.name().to_string(), v)
                })
                .collect();
            json!({
                "materials": [materials.name(p.rod_material), materials.name(p.other_material)],
                "other": if p.other_shape.is_none() { "wall" } else if p.other_fixed { "fixed rod" } else { "rod" },
                "radius": p.rod_shape.radius,
                "length": p.rod_shape.length,
                "young_modulus": [a.young_modulus, b.young_modulus],
                "poisson_ratio": [a.poisson_ratio, b.poisson_ratio],
                "patterns": patterns,
            })
        })
        .collect();
    json!({
        "time_step": time_step,
        "shortest_contact_time": report.shortest_contact,
        "max_time_step": report.max_time_step,
        "pairs": pairs,
    })
}

fn print_laws(world: &RodWorld, report: &TimeStepReport, time_step: f64) {
    let materials = world.dem.materials();
    for p in &report.pairs {
        let other = match (p.other_shape, p.other_fixed) {
            (None, _) => "wall",
            (Some(_), true) => "fixed rod",
            (Some(_), false) => "rod",
        };
        println!(
            "{} rod (r = {} m, L = {} m) on {} {}:",
            materials.name(p.rod_material).expect(REPORT_IDS),
            p.rod_shape.radius,
            p.rod_shape.length,
            materials.name(p.other_material).expect(REPORT_IDS),
            other
        );
        for l in &p.patterns {
            let (unit, damping) = if l.pattern.is_hertz() {
                ("N/m^1.5", format!("alpha = {:.4}", l.damping))
            } else {
                ("N/m", format!("c = {:.4e} N s/m", l.damping))
            };
            println!(
                "  {:<20} {:<6} k = {:.4e} {unit:<8} {damping:<24} m* = {:.4e} kg  contact {:.3e} s",
                l.pattern.name(),
                if l.pattern.is_hertz() { "hertz" } else { "linear" },
                l.k,
                l.mass,
                l.contact_time
            );
            let springs: Vec<String> = [
                ("tangential", l.tangential_time),
                ("rolling", l.rolling_time),
            ]
            .into_iter()
            .filter_map(|(name, t)| t.map(|t| format!("{name} spring half period {t:.3e} s")))
            .collect();
            if !springs.is_empty() {
                println!("  {:<20} {}", "", springs.join(", "));
            }
            if let Some(d) = l.inclined {
                let ks: Vec<String> = d
                    .k_at_deg
                    .iter()
                    .map(|(deg, k)| format!("{deg:.0}°: {k:.3e}"))
                    .collect();
                println!(
                    "  {:<20} k at {}; parallel below {:.2e}° at overlap {:.2e} m",
                    "",
                    ks.join(", "),
                    d.switch_angle_deg,
                    d.switch_overlap
                );
            }
        }
    }
    println!(
        "shortest contact or spring half period {:.3e} s; time step {:.3e} s (limit {:.3e} s)",
        report.shortest_contact, time_step, report.max_time_step
    );
}
