//! Running a scene: stepping under either contact model, sampling the rods and contacts, and
//! writing the run's folder (`trajectory.csv`, `contacts.csv`, `summary.json`,
//! `x_history.png`, `snapshots.png`, `vtk/`). Every file is written whole (temporary name,
//! then rename).

use crate::app::output::{
    self, plot_lines, plot_snapshots, write_contacts_csv, write_trajectory_csv, write_vtk_series,
    ContactSample, OutputError, RodOutline, RodPose, RodSample, Series,
};
use crate::app::scene::{BuiltScene, Scene, SceneError};
use crate::contact::geometry::RodAxis;
use crate::pipeline::RodHandle;
use crate::world::{ContactModel, RodWorld};
use rapier3d_f64::geometry::ColliderHandle;
use rapier3d_f64::math::Vector;
use serde::Serialize;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How to run a scene.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// The contact model.
    pub model: ContactModel,
    /// Where to write the run's files (`None`: nothing is written).
    pub out_dir: Option<PathBuf>,
    /// Show a progress bar on stderr.
    pub progress: bool,
    /// Draw the progress bar in this group (runs in parallel threads share one terminal).
    pub progress_group: Option<indicatif::MultiProgress>,
    /// Override the scene's duration (s).
    pub duration: Option<f64>,
    /// Short name for titles (default: the scene's name).
    pub label: Option<String>,
}

/// An error of a run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scene is invalid.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// An output file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A rod's state became non-finite.
    #[error("the simulation diverged at t = {time} s (rod {rod} is no longer finite)")]
    Diverged {
        /// Simulated time (s).
        time: f64,
        /// The rod.
        rod: usize,
    },
}

/// What `summary.json` holds.
#[derive(Clone, Debug, Serialize)]
pub struct RunSummary {
    /// The scene's name.
    pub scene: String,
    /// The contact model.
    pub model: ContactModel,
    /// Steps taken.
    pub steps: u64,
    /// The time step (s).
    pub time_step: f64,
    /// Simulated time (s).
    pub duration: f64,
    /// Wall-clock time of the stepping (s), output excluded.
    pub wall_time_s: f64,
    /// Wall-clock seconds per simulated second.
    pub wall_time_per_simulated_second: f64,
    /// Kinetic + gravitational + elastic energy at the start (J).
    pub energy_start: f64,
    /// The same at the end (J).
    pub energy_end: f64,
    /// Its largest value over the samples (J).
    pub energy_max: f64,
    /// Largest overlap seen in any contact over the run (m).
    pub largest_overlap: f64,
    /// Contact-steps per pattern (a contact active for n steps counts n); under rapier's
    /// contacts, manifolds with points, under `rapier`.
    pub contact_counts: BTreeMap<String, u64>,
    /// Final centre of every rod (m), scene order.
    pub final_positions: Vec<[f64; 3]>,
    /// For every free rod, the first time it touches a fixed rod (s).
    pub time_to_reach_fixed: Vec<Option<f64>>,
    /// Warnings from the scene.
    pub warnings: Vec<String>,
}

/// The result of a run: the summary and the sampled x histories.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// The summary.
    pub summary: RunSummary,
    /// Sample times (s).
    pub times: Vec<f64>,
    /// x of every rod at the sample times (m), scene order.
    pub x: Vec<Vec<f64>>,
    /// Whether each rod is fixed.
    pub fixed: Vec<bool>,
}

/// Energy of the rods: kinetic, gravitational, elastic (J).
fn energy(world: &RodWorld) -> f64 {
    let elastic = if world.contact_model() == ContactModel::Paper {
        world.elastic_energy()
    } else {
        0.0
    };
    world.kinetic_energy() + world.potential_energy() + elastic
}

fn axis_of(world: &RodWorld, rod: RodHandle) -> RodAxis {
    let rb = world.rod_body(rod);
    let (_, shape, _) = world.dem.rods().nth(rod.index).expect("rod of this world");
    RodAxis {
        center: rb.translation(),
        axis: *rb.rotation() * Vector::Z,
        half_length: 0.5 * shape.length,
        radius: shape.radius,
    }
}

/// Runs a scene and, with `out_dir`, writes its files.
pub fn run_scene(scene: &Scene, options: &RunOptions) -> Result<RunResult, RunError> {
    let BuiltScene {
        mut world,
        rods,
        fixed,
        warnings,
        chute,
        mut bulk, // bulk: pours, sinks, measurements (src/app/bulk)
        ..
    } = scene.build()?;
    if options.model == ContactModel::Rapier {
        world.use_stock_contacts();
    }
    let duration = options.duration.unwrap_or(scene.duration);
    let dt = world.time_step();
    let total_steps = (duration / dt).ceil() as u64;
    let names = body_names(&world, &rods);
    let every = |interval: f64| ((interval / dt).round() as u64).max(1);
    let (sample_every, contact_every, vtk_every) = (
        every(scene.output.sample_interval),
        every(scene.output.contact_interval),
        every(scene.output.vtk_interval),
    );
    let snapshot_every = (total_steps / 5).max(1);

    let mut trajectory = Vec::new();
    let mut contacts = Vec::new();
    let mut frames = Vec::new();
    let mut snapshots = Vec::new();
    let (mut times, mut x) = (Vec::new(), vec![Vec::new(); rods.len()]);
    let mut counts: BTreeMap<String, u64> = BTreeMap::new();
    let mut largest_overlap = 0.0f64;
    let mut time_to_fixed = vec![None; rods.len()];
    let index_of: HashMap<ColliderHandle, usize> = rods
        .iter()
        .enumerate()
        .map(|(i, r)| (r.collider, i))
        .collect();
    let energy_start = energy(&world);
    let mut energy_max = energy_start;

    let bar = options
        .progress
        .then(|| progress_bar(total_steps, &scene_name(scene), options.model));
    let started = Instant::now();
    for step in 0..=total_steps {
        if step > 0 {
            // bulk: pour the rods due and empty the sinks before the step
            bulk.before_step(&mut world)
                .map_err(|e| RunError::Scene(e.into()))?;
            world.step();
            record_contacts(&world, &mut counts, &mut largest_overlap);
            let now = world.time();
            for_each_touching(&world, |a, b| {
                for (rod, other) in [(a, b), (b, a)] {
                    if let (Some(&i), Some(&j)) = (index_of.get(&rod), index_of.get(&other)) {
                        if !fixed[i] && fixed[j] && time_to_fixed[i].is_none() {
                            time_to_fixed[i] = Some(now);
                        }
                    }
                }
            });
        }
        bulk.after_step(&world); // bulk: measurements and sink totals due now
        let t = world.time();
        let last_sample = times.last().copied();
        if (step % sample_every == 0 || step == total_steps)
            && last_sample.is_none_or(|last| t - last > 0.5 * dt)
        {
            times.push(t);
            for (i, rod) in rods.iter().enumerate() {
                if world.dem.is_removed(rod.index) {
                    continue; // bulk: taken out by a sink
                }
                let rb = world.rod_body(*rod);
                let (p, q, v, w) = (rb.translation(), *rb.rotation(), rb.linvel(), rb.angvel());
                if !(p.is_finite() && v.is_finite() && w.is_finite()) {
                    return Err(RunError::Diverged { time: t, rod: i });
                }
                x[i].push(p.x);
                trajectory.push(RodSample {
                    time: t,
                    rod: i,
                    position: p.to_array(),
                    quaternion: [q.x, q.y, q.z, q.w],
                    linvel: v.to_array(),
                    angvel: w.to_array(),
                });
            }
            energy_max = energy_max.max(energy(&world));
        }
        if step % contact_every == 0 {
            sample_contacts(&world, &names, &mut contacts);
        }
        if step % vtk_every == 0 || step == total_steps {
            let t = world.time();
            if frames.last().is_none_or(|(last, _)| t - last > 0.5 * dt) {
                frames.push((t, poses(&world, &rods, &fixed)));
            }
        }
        if step % snapshot_every == 0 || step == total_steps {
            let t = world.time();
            if snapshots.last().is_none_or(|(last, _)| t - last > 0.5 * dt) {
                snapshots.push((t, outlines(&world, &rods, &fixed)));
            }
        }
        if let Some(bar) = &bar {
            if step % 2000 == 0 {
                bar.set_position(step);
                bar.set_message(format!("t = {:.4} s", world.time()));
            }
        }
    }
    let wall = started.elapsed().as_secs_f64();
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    let summary = RunSummary {
        scene: scene_name(scene),
        model: options.model,
        steps: world.steps(),
        time_step: dt,
        duration: world.time(),
        wall_time_s: wall,
        wall_time_per_simulated_second: wall / world.time().max(f64::MIN_POSITIVE),
        energy_start,
        energy_end: energy(&world),
        energy_max,
        largest_overlap,
        contact_counts: counts,
        final_positions: rods
            .iter()
            .map(|r| match world.dem.is_removed(r.index) {
                true => [f64::NAN; 3], // bulk: removed by a sink (null in JSON)
                false => world.rod_body(*r).translation().to_array(),
            })
            .collect(),
        time_to_reach_fixed: time_to_fixed
            .iter()
            .zip(&fixed)
            .filter(|(_, &f)| !f)
            .map(|(t, _)| *t)
            .collect(),
        warnings,
    };
    let result = RunResult {
        summary,
        times,
        x,
        fixed: fixed.clone(),
    };
    if let Some(dir) = &options.out_dir {
        std::fs::create_dir_all(dir).map_err(|source| OutputError::Io {
            path: dir.clone(),
            source,
        })?;
        write_trajectory_csv(&dir.join("trajectory.csv"), &trajectory)?;
        write_contacts_csv(&dir.join("contacts.csv"), &contacts)?;
        write_vtk_series(&dir.join("vtk"), &frames)?;
        crate::app::viewer::write_geometry_json(&dir.join("geometry.json"), &world)?;
        let json = serde_json::to_string_pretty(&result.summary).expect("summary serialises");
        output::write_atomic(&dir.join("summary.json"), |w| w.write_all(json.as_bytes()))?;
        bulk.finish(dir, &world)?; // bulk: measure_*, sink_*, bulk_summary.json, packing.csv
        let label = options.label.clone().unwrap_or_else(|| scene_name(scene));
        plot_x_history(&dir.join("x_history.png"), &result, &label)?;
        let (xr, yr) = match chute {
            Some(c) => ((0.0, c.length), (-0.5 * c.width, 0.5 * c.width)),
            None => extent(&snapshots),
        };
        plot_snapshots(
            &dir.join("snapshots.png"),
            &format!(
                "{}: rods seen from above ({:?} contacts)",
                scene_name(scene),
                options.model
            ),
            xr,
            yr,
            &snapshots,
        )?;
    }
    Ok(result)
}

/// The scene's name, or "scene".
pub fn scene_name(scene: &Scene) -> String {
    scene.name.clone().unwrap_or_else(|| "scene".to_string())
}

fn progress_bar(total: u64, name: &str, model: ContactModel) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{prefix} [{bar:30}] {pos}/{len} steps, {per_sec}, ETA {eta} {msg}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_prefix(format!("{name} ({model:?})"));
    bar
}

/// Names for contact records: `rodN`, `wallN`.
fn body_names(world: &RodWorld, rods: &[RodHandle]) -> HashMap<ColliderHandle, String> {
    let mut names = HashMap::new();
    for (i, r) in rods.iter().enumerate() {
        names.insert(r.collider, format!("rod{i}"));
    }
    for (i, (w, _)) in world.walls().iter().enumerate() {
        names.insert(w.collider, format!("wall{i}"));
    }
    names
}

fn name(names: &HashMap<ColliderHandle, String>, c: ColliderHandle) -> String {
    names
        .get(&c)
        .cloned()
        .unwrap_or_else(|| "other".to_string())
}

/// Calls `f` for every collider pair in contact after the last step, under either model.
fn for_each_touching(world: &RodWorld, mut f: impl FnMut(ColliderHandle, ColliderHandle)) {
    match world.contact_model() {
        ContactModel::Paper => {
            for c in world.contacts() {
                f(c.collider1, c.collider2);
            }
        }
        ContactModel::Rapier => {
            for p in world.physics.narrow_phase.contact_pairs() {
                if p.manifolds()
                    .iter()
                    .any(|m| m.points.iter().any(|q| q.dist <= 0.0))
                {
                    f(p.collider1, p.collider2);
                }
            }
        }
    }
}

/// Counts contact-steps per pattern and the largest overlap.
fn record_contacts(world: &RodWorld, counts: &mut BTreeMap<String, u64>, largest: &mut f64) {
    match world.contact_model() {
        ContactModel::Paper => {
            for c in world.contacts() {
                *counts.entry(c.pattern().name().to_string()).or_default() += 1;
                *largest = largest.max(c.forces.overlap);
            }
        }
        ContactModel::Rapier => {
            for pair in world.physics.narrow_phase.contact_pairs() {
                for m in pair.manifolds() {
                    if m.points.is_empty() {
                        continue;
                    }
                    *counts.entry("rapier".to_string()).or_default() += 1;
                    for p in &m.points {
                        *largest = largest.max(-p.dist);
                    }
                }
            }
        }
    }
}

fn sample_contacts(
    world: &RodWorld,
    names: &HashMap<ColliderHandle, String>,
    out: &mut Vec<ContactSample>,
) {
    let t = world.time();
    match world.contact_model() {
        ContactModel::Paper => {
            for c in world.contacts() {
                out.push(ContactSample {
                    time: t,
                    body1: name(names, c.collider1),
                    body2: name(names, c.collider2),
                    pattern: c.pattern().name().to_string(),
                    overlap: c.forces.overlap,
                    normal_force: c.forces.normal_force,
                    tangential_force: c.forces.tangential_force.length(),
                    point: c.forces.point.to_array(),
                });
            }
        }
        ContactModel::Rapier => {
            let dt = world.time_step();
            for pair in world.physics.narrow_phase.contact_pairs() {
                let Some(c1) = world.physics.colliders.get(pair.collider1) else {
                    continue;
                };
                for m in pair.manifolds() {
                    if m.points.is_empty() {
                        continue;
                    }
                    let impulse: f64 = m.points.iter().map(|p| p.data.impulse).sum();
                    let overlap = m.points.iter().map(|p| -p.dist).fold(f64::MIN, f64::max);
                    let point = c1.position().transform_point(m.points[0].local_p1);
                    out.push(ContactSample {
                        time: t,
                        body1: name(names, pair.collider1),
                        body2: name(names, pair.collider2),
                        pattern: "rapier".to_string(),
                        overlap,
                        normal_force: impulse / dt,
                        tangential_force: 0.0,
                        point: point.to_array(),
                    });
                }
            }
        }
    }
}

fn poses(world: &RodWorld, rods: &[RodHandle], fixed: &[bool]) -> Vec<RodPose> {
    rods.iter()
        .zip(fixed)
        .filter(|(r, _)| !world.dem.is_removed(r.index)) // bulk: sinks
        .map(|(r, &f)| {
            let a = axis_of(world, *r);
            RodPose {
                center: a.center.to_array(),
                axis: a.axis.to_array(),
                half_length: a.half_length,
                radius: a.radius,
                fixed: f,
            }
        })
        .collect()
}

fn outlines(world: &RodWorld, rods: &[RodHandle], fixed: &[bool]) -> Vec<RodOutline> {
    rods.iter()
        .zip(fixed)
        .filter(|(r, _)| !world.dem.is_removed(r.index)) // bulk: sinks
        .map(|(r, &f)| {
            let a = axis_of(world, *r);
            RodOutline {
                center: [a.center.x, a.center.y],
                axis: [a.axis.x, a.axis.y],
                half_length: a.half_length,
                radius: a.radius,
                fixed: f,
            }
        })
        .collect()
}

fn extent(snapshots: &[(f64, Vec<RodOutline>)]) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (_, rods) in snapshots {
        for r in rods {
            let reach = r.half_length + r.radius;
            x0 = x0.min(r.center[0] - reach);
            x1 = x1.max(r.center[0] + reach);
            y0 = y0.min(r.center[1] - reach);
            y1 = y1.max(r.center[1] + reach);
        }
    }
    ((x0, x1), (y0, y1))
}

/// `x_history.png`: x of every rod against time, as in the paper's Fig 10.
pub fn plot_x_history(path: &Path, run: &RunResult, title: &str) -> Result<(), OutputError> {
    let series = x_series(run, "");
    plot_lines(
        path,
        &format!(
            "{title}: x of each rod, {} contacts",
            model_name(run.summary.model)
        ),
        "time t (s)",
        "x down the chute (mm)",
        &series,
    )
}

/// The x histories of a run as plot series (mm), labelled `prefix rodN`, fixed rods grey.
pub fn x_series(run: &RunResult, prefix: &str) -> Vec<Series> {
    run.x
        .iter()
        .enumerate()
        .map(|(i, xs)| Series {
            label: format!(
                "{prefix}rod {i}{}",
                if run.fixed[i] { " (fixed)" } else { "" }
            ),
            points: run
                .times
                .iter()
                .zip(xs)
                .map(|(t, x)| (*t, x * 1e3))
                .collect(),
            color: if run.fixed[i] {
                (128, 128, 128)
            } else {
                output::palette(i)
            },
            dashed: false,
        })
        .collect()
}

/// One run of a comparison: a label (scene and model) and its result.
pub struct LabelledRun {
    /// Short label, e.g. `brass_a/paper`.
    pub label: String,
    /// The result.
    pub run: RunResult,
}

/// Writes the side-by-side pictures and the table of a set of runs into `dir`:
/// `laws_<scene>.png` (each scene run under both models: the paper's laws solid, rapier's
/// dashed), `paper_runs.png` (every run under the paper's laws, e.g. brass against acrylic as
/// in Fig 10b), and `comparison.md` (final positions, time to reach the fixed rods, wall time).
/// Returns the paths written.
pub fn write_comparison(dir: &Path, runs: &[LabelledRun]) -> Result<Vec<PathBuf>, OutputError> {
    std::fs::create_dir_all(dir).map_err(|source| OutputError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut written = Vec::new();
    let mut scenes: Vec<&str> = runs.iter().map(|r| r.run.summary.scene.as_str()).collect();
    scenes.dedup();
    for (si, scene) in scenes.iter().enumerate() {
        let of_scene: Vec<&LabelledRun> = runs
            .iter()
            .filter(|r| r.run.summary.scene == *scene)
            .collect();
        if of_scene.len() < 2 {
            continue;
        }
        let mut series = Vec::new();
        for r in &of_scene {
            let dashed = r.run.summary.model == ContactModel::Rapier;
            for mut s in x_series(&r.run, &format!("{}: ", model_name(r.run.summary.model))) {
                s.dashed = dashed;
                series.push(s);
            }
        }
        let path = dir.join(format!("laws_{}.png", short_label(&of_scene[0].label, si)));
        plot_lines(
            &path,
            &format!(
                "{}: paper's laws (solid), stock rapier (dashed)",
                of_scene[0].label.split('/').next().unwrap_or(scene)
            ),
            "time t (s)",
            "x down the chute (mm)",
            &series,
        )?;
        written.push(path);
    }
    let paper: Vec<&LabelledRun> = runs
        .iter()
        .filter(|r| r.run.summary.model == ContactModel::Paper)
        .collect();
    if paper.len() > 1 {
        let mut series = Vec::new();
        for (k, r) in paper.iter().enumerate() {
            for mut s in x_series(&r.run, &format!("{}: ", r.label)) {
                s.dashed = k % 2 == 1;
                series.push(s);
            }
        }
        let path = dir.join("paper_runs.png");
        let title = if paper.len() == 2 {
            format!(
                "paper's laws: {} (solid) against {} (dashed)",
                paper[0].label, paper[1].label
            )
        } else {
            "paper's laws: every run (solid and dashed alternate between runs)".to_string()
        };
        plot_lines(
            &path,
            &title,
            "time t (s)",
            "x down the chute (mm)",
            &series,
        )?;
        written.push(path);
    }
    let table = comparison_table(runs);
    let path = dir.join("comparison.md");
    output::write_atomic(&path, |w| w.write_all(table.as_bytes()))?;
    written.push(path);
    Ok(written)
}

fn model_name(model: ContactModel) -> &'static str {
    match model {
        ContactModel::Paper => "paper",
        ContactModel::Rapier => "rapier",
    }
}

fn short_label(label: &str, index: usize) -> String {
    let base = label.split('/').next().unwrap_or("");
    if base.is_empty() {
        format!("scene{index}")
    } else {
        base.chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '_' {
                    c
                } else {
                    '_'
                }
            })
            .collect()
    }
}

/// The comparison table (markdown).
pub fn comparison_table(runs: &[LabelledRun]) -> String {
    let mut s = String::from(
        "| run | steps | time step (s) | wall time (s) | wall s per simulated s | final x of the free rods (mm) | first touch of a fixed rod (s) | largest overlap (m) | energy start -> end (J) |\n|---|---:|---:|---:|---:|---|---|---:|---|\n",
    );
    for r in runs {
        let m = &r.run.summary;
        let free_x: Vec<String> = m
            .final_positions
            .iter()
            .zip(&r.run.fixed)
            .filter(|(_, &f)| !f)
            .map(|(p, _)| format!("{:.1}", p[0] * 1e3))
            .collect();
        let touch: Vec<String> = m
            .time_to_reach_fixed
            .iter()
            .map(|t| t.map_or("-".to_string(), |t| format!("{t:.3}")))
            .collect();
        s.push_str(&format!(
            "| {} | {} | {:.3e} | {:.2} | {:.2} | {} | {} | {:.2e} | {:.4e} -> {:.4e} |\n",
            r.label,
            m.steps,
            m.time_step,
            m.wall_time_s,
            m.wall_time_per_simulated_second,
            free_x.join(", "),
            touch.join(", "),
            m.largest_overlap,
            m.energy_start,
            m.energy_end
        ));
    }
    s
}
