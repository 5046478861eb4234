//! The stepping loop: a fresh or resumed [`Run`] steps its world, calling its actions before
//! and its guards and recorders after every step, writes checkpoints, and stops at the end,
//! on a signal, or on a guard's error.
//!
//! At a step boundary, in order: the actions act (pour, sink), the world steps, the guards
//! check the step (rapier's quarantine, the overlaps), every recorder's `after_step`; then,
//! at a step where a recorder samples, the health check (every value finite, the energy)
//! and the samples; a periodic checkpoint; at the last step, the final checkpoint, then the
//! recorders that sample the end. A signal is looked at before each step.

use super::action::Action;
use super::checkpoint::{Checkpoint, RunSettings, CHECKPOINT_FILE};
use super::folder;
use super::guards::{energy, GuardSpec, GuardState, Guards};
use super::recorder::{Frame, Recorder, RodTable};
use super::registry::{actions, recorders, RunContext};
use super::{scene_name, signal, RunError, RunOptions, RunResult, RunStatus};
use crate::app::output::write_atomic;
use crate::app::scene::{BuiltScene, Scene};
use crate::world::{ContactModel, RodWorld, WorldSnapshot};
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::time::Instant;

/// The last state that passed the health check, for the checkpoint of a failed run.
struct LastGood {
    world: WorldSnapshot,
    actions: BTreeMap<String, serde_json::Value>,
    guards: GuardState,
}

/// A run in progress.
pub(super) struct Run {
    world: RodWorld,
    rods: RodTable,
    recorders: Vec<Box<dyn Recorder>>,
    actions: Vec<Box<dyn Action>>,
    guards: Guards,
    dir: Option<PathBuf>,
    scene: Scene,
    settings: RunSettings,
    total_steps: u64,
    checkpoint_steps: Option<u64>,
    resumed: bool,
    /// Wall time (s) of the parts of the run before this one (a resumed run's checkpoint).
    wall_before: f64,
    /// When this part started stepping, for the wall time a checkpoint records.
    part_started: Option<Instant>,
    scene_warnings: Vec<String>,
    progress: bool,
    progress_group: Option<indicatif::MultiProgress>,
    handle_signals: bool,
    checkpoint: Option<PathBuf>,
    last_good: Option<LastGood>,
    /// The first step after the last one checked at which some recorder samples (0: not
    /// known yet): the steps before it skip asking every recorder (a division each, every
    /// step). The recorders' intervals are fixed for a run.
    next_sample: u64,
}

fn option_error(option: &'static str, value: f64, reason: &str) -> RunError {
    // as typed for ordinary values, in exponent form for the very small and the very large
    let value = if value != 0.0 && !(1e-4..1e9).contains(&value.abs()) {
        format!("{value:e}")
    } else {
        value.to_string()
    };
    RunError::Option {
        option,
        value,
        reason: reason.to_string(),
    }
}

fn positive(option: &'static str, value: Option<f64>, unit: &str) -> Result<(), RunError> {
    match value {
        Some(v) if !(v > 0.0 && v.is_finite()) => Err(option_error(
            option,
            v,
            &format!("must be a positive finite number of {unit}"),
        )),
        _ => Ok(()),
    }
}

/// The guards' thresholds: the scene's, with the command line's cap.
fn guard_spec(scene: &Scene, max_steps: Option<f64>) -> Result<GuardSpec, RunError> {
    positive("--max-steps", max_steps, "steps")?;
    let mut spec = scene.guards.unwrap_or_default();
    if let Some(cap) = max_steps {
        spec.max_steps = cap;
    }
    spec.validate()
        .map_err(|e| RunError::Scene(crate::app::scene::SceneError::from(e)))?;
    Ok(spec)
}

/// The remarks on a run of `duration` (s) at its step `dt` (s) under `model`
/// ([`Scene::step_warnings`]), and the steps it runs, refused above `cap` steps: to its
/// duration, or `steps` (`--steps`) if fewer.
fn run_length(
    scene: &Scene,
    model: ContactModel,
    duration: f64,
    dt: f64,
    cap: f64,
    steps: Option<u64>,
) -> Result<(Vec<String>, u64), RunError> {
    let name = match model {
        ContactModel::Rapier => "rapier's time step",
        ContactModel::Paper => "the time step",
    };
    let total = step_count(duration, dt, cap)?;
    Ok((
        scene.step_warnings(duration, dt, name),
        steps.map_or(total, |n| total.min(n)),
    ))
}

/// Steps to reach `duration` at `dt`, refused above the cap (a sweep checks its variants
/// with it before it runs them).
pub(crate) fn step_count(duration: f64, dt: f64, cap: f64) -> Result<u64, RunError> {
    let steps = (duration / dt).ceil();
    if steps > cap || steps.is_nan() {
        return Err(RunError::TooManySteps {
            steps,
            duration,
            time_step: dt,
            cap,
        });
    }
    Ok(steps as u64)
}

/// A fresh run checked and built, before anything is written: what [`Run::fresh`] starts and
/// [`Run::check`] drops.
struct Planned<'a> {
    world: RodWorld,
    warnings: Vec<String>,
    spec: GuardSpec,
    settings: RunSettings,
    ctx: RunContext<'a>,
    total_steps: u64,
}

impl Run {
    /// A fresh run of `scene`: built, its folder prepared, its recorders started.
    pub(super) fn fresh(scene: &Scene, options: &RunOptions) -> Result<Run, RunError> {
        let Planned {
            world,
            warnings,
            spec,
            settings,
            ctx,
            total_steps,
        } = Self::plan(scene, options)?;
        let mut recorders = recorders(&ctx);
        let actions = actions(&ctx);
        if let Some(dir) = &options.out_dir {
            let files: Vec<PathBuf> = recorders.iter().flat_map(|r| r.files()).collect();
            folder::prepare(dir, &files, options.force)?;
        }
        let energy_source =
            actions.iter().any(|a| a.adds_energy()) || !world.moving_walls().is_empty();
        let guards = Guards {
            spec,
            energy_source,
            state: GuardState::start(&world),
        };
        let rods = RodTable::of(&world);
        let frame = Frame::now(&world, &rods);
        for r in &mut recorders {
            r.start(options.out_dir.as_deref(), &frame)?;
        }
        let checkpoint_steps = options.checkpoint_every.map(|t| ctx.every(t));
        Ok(Run {
            world,
            rods,
            recorders,
            actions,
            guards,
            dir: options.out_dir.clone(),
            scene: scene.clone(),
            settings,
            total_steps,
            checkpoint_steps,
            resumed: false,
            wall_before: 0.0,
            part_started: None,
            scene_warnings: warnings,
            progress: options.progress,
            progress_group: options.progress_group.clone(),
            handle_signals: options.handle_signals,
            checkpoint: None,
            last_good: None,
            next_sample: 0,
        })
    }

    /// What [`Run::fresh`] checks before it writes anything (the options, the scene's values,
    /// the step count, the run folder), without writing anything.
    pub(super) fn check(scene: &Scene, options: &RunOptions) -> Result<(), RunError> {
        let planned = Self::plan(scene, options)?;
        if let Some(dir) = &options.out_dir {
            let files: Vec<PathBuf> = recorders(&planned.ctx)
                .iter()
                .flat_map(|r| r.files())
                .collect();
            folder::check(dir, &files, options.force)?;
        }
        Ok(())
    }

    /// The run checked and its world built.
    fn plan<'a>(scene: &'a Scene, options: &RunOptions) -> Result<Planned<'a>, RunError> {
        let duration = options.duration.unwrap_or(scene.duration);
        positive("duration", Some(duration), "seconds")?;
        positive("--checkpoint-every", options.checkpoint_every, "seconds")?;
        if options.steps == Some(0) {
            return Err(option_error("--steps", 0.0, "must be at least 1"));
        }
        if options.checkpoint_every.is_some() {
            if options.out_dir.is_none() {
                return Err(option_error(
                    "--checkpoint-every",
                    options.checkpoint_every.unwrap_or(0.0),
                    "needs an output folder (--out)",
                ));
            }
            if options.model == ContactModel::Rapier {
                return Err(option_error(
                    "--checkpoint-every",
                    options.checkpoint_every.unwrap_or(0.0),
                    "works with the paper's contacts only (--law paper): rapier's solver \
                     state is not saved",
                ));
            }
        }
        let spec = guard_spec(scene, options.max_steps)?;
        let built = scene.build_world()?;
        let BuiltScene {
            mut world,
            mut warnings,
            chute,
            bulk,
            ..
        } = built;
        if options.model == ContactModel::Rapier {
            world.use_stock_contacts();
        }
        let dt = world.time_step();
        if let Some(every) = options.checkpoint_every.filter(|&t| t < dt) {
            // a checkpoint is written and synced to disk each time: one every step would
            // make the run crawl, for no state that is not in the next one
            return Err(option_error(
                "--checkpoint-every",
                every,
                &format!("must be at least the time step {dt:.3e} s"),
            ));
        }
        let (remarks, total_steps) = run_length(
            scene,
            options.model,
            duration,
            dt,
            spec.max_steps,
            options.steps,
        )?;
        warnings.extend(remarks);
        let settings = RunSettings {
            model: options.model,
            duration,
            label: options.label.clone().unwrap_or_else(|| scene_name(scene)),
            checkpoint_every: options.checkpoint_every,
            max_steps: spec.max_steps,
            steps: options.steps,
        };
        let ctx = RunContext {
            scene,
            model: options.model,
            time_step: dt,
            total_steps,
            label: settings.label.clone(),
            chute,
            bulk: Rc::new(RefCell::new(bulk)),
        };
        Ok(Planned {
            world,
            warnings,
            spec,
            settings,
            ctx,
            total_steps,
        })
    }

    /// The run of the checkpoint at `path`, continued in its folder up to `duration`.
    pub(super) fn resumed(
        path: &Path,
        duration: Option<f64>,
        options: &RunOptions,
    ) -> Result<Run, RunError> {
        let cp = Checkpoint::read(path)?;
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let mut settings = cp.run.clone();
        if let Some(d) = duration {
            positive("--duration", Some(d), "seconds")?;
            if d < cp.world.time {
                return Err(option_error(
                    "--duration",
                    d,
                    &format!(
                        "must not be shorter than the {} s the checkpoint has simulated",
                        cp.world.time
                    ),
                ));
            }
            settings.duration = d;
            // a new end: the one `--steps` set is lifted
            settings.steps = None;
        }
        let scene = cp.scene.clone();
        let built = scene.build_world()?;
        let world = RodWorld::load(&cp.world)?;
        let dt = world.time_step();
        let (remarks, total_steps) = run_length(
            &scene,
            settings.model,
            settings.duration,
            dt,
            settings.max_steps,
            settings.steps,
        )?;
        let mut scene_warnings = built.warnings;
        scene_warnings.extend(remarks);
        let ctx = RunContext {
            scene: &scene,
            model: settings.model,
            time_step: dt,
            total_steps,
            label: settings.label.clone(),
            chute: built.chute,
            bulk: Rc::new(RefCell::new(built.bulk)),
        };
        let mut recorders = recorders(&ctx);
        let mut actions = actions(&ctx);
        for a in &mut actions {
            let state = cp.actions.get(a.name()).unwrap_or(&serde_json::Value::Null);
            a.restore(state)?;
        }
        for r in &mut recorders {
            let state = cp
                .recorders
                .get(r.name())
                .unwrap_or(&serde_json::Value::Null);
            r.resume(&dir, state)?;
        }
        let energy_source =
            actions.iter().any(|a| a.adds_energy()) || !world.moving_walls().is_empty();
        let guards = Guards {
            spec: GuardSpec {
                max_steps: settings.max_steps,
                ..scene.guards.unwrap_or_default()
            },
            energy_source,
            state: cp.guards.clone(),
        };
        let rods = RodTable::of(&world);
        let checkpoint_steps = settings.checkpoint_every.map(|t| ctx.every(t));
        Ok(Run {
            world,
            rods,
            recorders,
            actions,
            guards,
            dir: Some(dir),
            scene,
            settings,
            total_steps,
            checkpoint_steps,
            resumed: true,
            wall_before: cp.wall_time_s,
            part_started: None,
            scene_warnings,
            progress: options.progress,
            progress_group: options.progress_group.clone(),
            handle_signals: options.handle_signals,
            checkpoint: Some(path.to_path_buf()),
            last_good: None,
            next_sample: 0,
        })
    }

    /// Steps to the end (or a signal), then closes every output.
    pub(super) fn run(mut self) -> Result<RunResult, RunError> {
        if self.handle_signals {
            signal::install().map_err(|e| RunError::Folder {
                path: PathBuf::from("(signals)"),
                message: format!("cannot install the SIGINT/SIGTERM handlers: {e}"),
            })?;
        }
        let bar = self.progress.then(|| self.progress_bar());
        self.part_started = Some(Instant::now());
        let mut step = self.world.steps();
        if !self.resumed {
            self.sample(step, false).map_err(|e| self.fail(e))?;
        }
        let mut stopped_by = None;
        while step < self.total_steps {
            if self.handle_signals {
                if let Some(s) = signal::pending() {
                    stopped_by = Some(s);
                    break;
                }
            }
            self.advance(step).map_err(|e| self.fail(e))?;
            step = self.world.steps();
            self.sample(step, false).map_err(|e| self.fail(e))?;
            let due = self.checkpoint_steps.is_some_and(|k| step % k == 0);
            if due && step < self.total_steps {
                self.write_checkpoint(None)?;
            }
            if let Some(bar) = &bar {
                if step % 2000 == 0 {
                    bar.set_position(step);
                    bar.set_message(format!("t = {:.4} s", self.world.time()));
                }
            }
        }
        let wall = self.wall_so_far();
        if let Some(bar) = bar {
            bar.finish_and_clear();
        }
        let can_save = self.dir.is_some() && self.settings.model == ContactModel::Paper;
        if can_save && (stopped_by.is_some() || self.checkpoint_steps.is_some()) {
            self.write_checkpoint(None)?;
        }
        if stopped_by.is_none() {
            self.sample(step, true).map_err(|e| self.fail(e))?;
        }
        self.finish(wall, stopped_by)
    }

    /// One step: the actions, the world's step, the guards' per-step checks, the recorders'
    /// `after_step`.
    fn advance(&mut self, step: u64) -> Result<(), RunError> {
        let time = self.world.time();
        for a in &mut self.actions {
            a.before_step(&mut self.world, step, time)?;
        }
        self.world.step();
        self.rods.refresh(&self.world);
        let step = self.world.steps();
        self.guards.after_step(&self.world, &self.rods, step)?;
        let frame = Frame {
            world: &self.world,
            rods: &self.rods,
            step,
            time: self.world.time(),
        };
        for r in &mut self.recorders {
            r.after_step(&frame)?;
        }
        Ok(())
    }

    /// The samples due at `step` (with `end`: those of recorders that sample the last step
    /// when it is not a multiple of their interval), after the health check.
    fn sample(&mut self, step: u64, end: bool) -> Result<(), RunError> {
        if !end && step < self.next_sample {
            return Ok(());
        }
        if !end {
            // the next multiple after `step` of every periodic recorder's interval
            self.next_sample = self
                .recorders
                .iter()
                .map(|r| r.interval())
                .filter(|&every| every != u64::MAX && every > 0)
                .map(|every| (step / every + 1) * every)
                .min()
                .unwrap_or(u64::MAX);
        }
        let due = |r: &dyn Recorder| {
            let every = r.interval();
            let periodic = every != u64::MAX && step % every == 0;
            if end {
                r.at_end() && !periodic
            } else {
                periodic
            }
        };
        if !self.recorders.iter().any(|r| due(r.as_ref())) {
            return Ok(());
        }
        self.guards.check(&self.world, &self.rods, step)?;
        if self.dir.is_some() && self.settings.model == ContactModel::Paper {
            self.last_good = Some(LastGood {
                world: self.world.save()?,
                actions: self.action_states(),
                guards: self.guards.state.clone(),
            });
        }
        let frame = Frame {
            world: &self.world,
            rods: &self.rods,
            step,
            time: self.world.time(),
        };
        for r in &mut self.recorders {
            if due(r.as_ref()) {
                r.sample(&frame)?;
            }
        }
        Ok(())
    }

    fn action_states(&self) -> BTreeMap<String, serde_json::Value> {
        self.actions
            .iter()
            .map(|a| (a.name().to_string(), a.save()))
            .collect()
    }

    /// Wall time (s) of the whole run so far: the earlier parts' and this one's.
    fn wall_so_far(&self) -> f64 {
        self.wall_before + self.part_started.map_or(0.0, |t| t.elapsed().as_secs_f64())
    }

    /// Flushes every recorder and writes `checkpoint.json`: of the current state, or of
    /// `last_good`.
    fn write_checkpoint(&mut self, last_good: Option<LastGood>) -> Result<PathBuf, RunError> {
        let dir = self
            .dir
            .clone()
            .expect("checkpoints are written into the run's folder");
        let mut states = BTreeMap::new();
        for r in &mut self.recorders {
            states.insert(r.name().to_string(), r.flush()?);
        }
        let (world, actions, guards) = match last_good {
            Some(g) => (g.world, g.actions, g.guards),
            None => (
                self.world.save()?,
                self.action_states(),
                self.guards.state.clone(),
            ),
        };
        let checkpoint = Checkpoint {
            format: super::CHECKPOINT_FORMAT.to_string(),
            version: super::CHECKPOINT_VERSION,
            scene: self.scene.clone(),
            run: self.settings.clone(),
            world,
            actions,
            recorders: states,
            guards,
            wall_time_s: self.wall_so_far(),
        };
        let path = dir.join(CHECKPOINT_FILE);
        checkpoint.write(&path)?;
        self.checkpoint = Some(path.clone());
        Ok(path)
    }

    /// A guard's error: flushes what was written, saves the last good state as the
    /// checkpoint and names it in the error.
    fn fail(&mut self, mut error: RunError) -> RunError {
        let last_good = self.last_good.take();
        let saved = match (&error, last_good) {
            (
                RunError::Diverged { .. } | RunError::Overlap { .. } | RunError::TooFast { .. },
                Some(g),
            ) => self.write_checkpoint(Some(g)).ok(),
            _ => {
                for r in &mut self.recorders {
                    let _ = r.flush();
                }
                None
            }
        };
        let frame = Frame::now(&self.world, &self.rods);
        for r in &mut self.recorders {
            // best effort: the error that stopped the run is the one to report
            let _ = r.on_failure(&frame);
        }
        match &mut error {
            RunError::Diverged { checkpoint, .. }
            | RunError::Overlap { checkpoint, .. }
            | RunError::TooFast { checkpoint, .. } => {
                *checkpoint = saved;
            }
            _ => {}
        }
        error
    }

    /// Closes every output and writes `summary.json`.
    fn finish(mut self, wall: f64, stopped_by: Option<i32>) -> Result<RunResult, RunError> {
        let mut result = RunResult::default();
        let frame = Frame::now(&self.world, &self.rods);
        for r in &mut self.recorders {
            r.finish(&frame, &mut result)?;
        }
        let time = self.world.time();
        let g = &self.guards.state;
        let s = &mut result.summary;
        s.scene = scene_name(&self.scene);
        s.model = self.settings.model;
        s.status = match stopped_by {
            Some(_) => RunStatus::Interrupted,
            None => RunStatus::Finished,
        };
        s.signal = stopped_by.map(|sig| signal::name(sig).to_string());
        s.steps = self.world.steps();
        s.time_step = self.world.time_step();
        s.duration = time;
        s.wall_time_s = wall;
        s.wall_time_per_simulated_second = wall / time.max(f64::MIN_POSITIVE);
        s.energy_start = g.energy_start;
        s.energy_end = energy(&self.world);
        s.energy_max = g.energy_max;
        s.largest_overlap_fraction = g.overlap_fraction;
        s.energy_growth = g.has_energy_scale().then_some(g.energy_growth);
        s.checkpoint = self.checkpoint.clone();
        s.guards = self.guards.spec;
        // the scene's warnings first, then those the recorders added as they closed
        s.warnings.splice(0..0, self.scene_warnings.iter().cloned());
        s.guard_warnings = g.warnings.clone();
        if let Some(dir) = &self.dir {
            let json = serde_json::to_string_pretty(&result.summary).expect("summary serialises");
            write_atomic(&dir.join("summary.json"), |w| w.write_all(json.as_bytes()))?;
        }
        Ok(result)
    }

    fn progress_bar(&self) -> indicatif::ProgressBar {
        let bar = indicatif::ProgressBar::new(self.total_steps);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{prefix} [{bar:30}] {pos}/{len} steps, {per_sec}, ETA {eta} {msg}",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        bar.set_prefix(format!(
            "{} ({:?})",
            scene_name(&self.scene),
            self.settings.model
        ));
        bar.set_position(self.world.steps());
        match &self.progress_group {
            Some(group) => group.add(bar),
            None => bar,
        }
    }
}
