//! The energy balance of the paper's chute runs and what the impact log finds that the
//! sampled contacts miss.
//!
//! Runs each scene given (default: the shipped arrangement-A chutes, brass and acrylic,
//! 0.6 s under the paper's laws) through the library, with the energy ledger and the impact
//! log, and writes into the output folder (default `validation/report/energy_balance`):
//! `energy_<scene>.csv` (the run's energy.csv, a row every sample interval), `energy_<scene>.png`
//! (its plot), `impacts_<scene>.csv` (every contact) and `results.md` (the figures printed).
//!
//! The balance closes when its sum stays within 1% of the largest change of any term: the
//! criterion of issue 9, checked at every step, not only at the rows.
//!
//! ```text
//! cargo run --release --example energy_balance [-- OUT_DIR [SCENE.json ...]]
//! ```

use rapier_rods::app::output::write_impacts_csv;
use rapier_rods::app::output::{
    plot_energy_balance, write_atomic, ClosingError, EnergySeries, ENERGY_HEADER,
};
use rapier_rods::app::scene::Scene;
use rapier_rods::impacts::Partner;
use rapier_rods::{EnergyBalance, Impact, ImpactLog};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What one run measured.
struct Findings {
    name: String,
    time_step: f64,
    steps: u64,
    /// Closing error at every step.
    every_step: ClosingError,
    /// Closing error at the rows of energy.csv.
    rows: ClosingError,
    first: EnergyBalance,
    last: EnergyBalance,
    impacts: Vec<Impact>,
    /// Contact samples (at the scene's contact interval): times and largest normal force.
    sample_times: Vec<f64>,
    sampled_records: usize,
    largest_sampled_force: f64,
    contact_interval: f64,
}

fn run(path: &Path, out: &Path) -> Result<Findings, Box<dyn std::error::Error>> {
    let scene = Scene::load(path)?;
    let mut built = scene.build()?;
    let world = &mut built.world;
    let dt = world.time_step();
    let steps = (scene.duration / dt).ceil() as u64;
    let every = |interval: f64| ((interval / dt).round() as u64).max(1);
    let (sample_every, contact_every) = (
        every(scene.output.sample_interval),
        every(scene.output.contact_interval),
    );
    let name = path.file_stem().unwrap().to_string_lossy().into_owned();
    let mut csv = ENERGY_HEADER.to_string();
    let mut series = EnergySeries::new();
    let mut rows = vec![series.push_row(&mut csv, world)];
    let first = rows[0];
    let mut every_step = ClosingError::default();
    every_step.add(&first, &first);
    let mut log = ImpactLog::new();
    let (mut sample_times, mut sampled_records, mut largest_sampled_force) = (vec![], 0, 0.0f64);
    for step in 1..=steps {
        world.step();
        log.record(world.contact_time(), world.time_step(), world.contacts());
        every_step.add(&world.energy(), &first);
        if step % sample_every == 0 || step == steps {
            rows.push(series.push_row(&mut csv, world));
        }
        if step % contact_every == 0 {
            // contacts.csv's sample: the records of this step
            sample_times.push(world.contact_time());
            sampled_records += world.contacts().len();
            for c in world.contacts() {
                largest_sampled_force = largest_sampled_force.max(c.forces.normal_force);
            }
        }
    }
    std::fs::create_dir_all(out)?;
    write_atomic(&out.join(format!("energy_{name}.csv")), |w| {
        w.write_all(csv.as_bytes())
    })?;
    plot_energy_balance(&out.join(format!("energy_{name}.png")), &rows)?;
    let impacts = log.clone().into_impacts();
    write_impacts_csv(&out.join(format!("impacts_{name}.csv")), log)?;
    Ok(Findings {
        name,
        time_step: dt,
        steps,
        every_step,
        rows: series.closing(),
        first,
        last: *rows.last().unwrap(),
        impacts,
        sample_times,
        sampled_records,
        largest_sampled_force,
        contact_interval: scene.output.contact_interval,
    })
}

fn report(f: &Findings, text: &mut String) {
    let verdict = |c: &ClosingError| if c.ratio() <= 0.01 { "PASS" } else { "FAIL" };
    let _ = writeln!(text, "## {}\n", f.name);
    let _ = writeln!(
        text,
        "{} steps of {:.4e} s. Energy balance (criterion: |total - total0| <= 1% of the largest change of a term):\n",
        f.steps, f.time_step
    );
    for (what, c) in [("every step", &f.every_step), ("energy.csv rows", &f.rows)] {
        let _ = writeln!(
            text,
            "- {what}: worst {:.3e} J at {:.4} s, largest term change {:.4e} J, ratio {:.4e} ({:.4}%): {}",
            c.worst,
            c.worst_time,
            c.largest_term,
            c.ratio(),
            100.0 * c.ratio(),
            verdict(c)
        );
    }
    let b = &f.last;
    let _ = writeln!(
        text,
        "- at {:.4} s: kinetic {:.4e} J (rotational {:.4e}), gravitational change {:.4e} J, elastic {:.3e} J, normal damping {:.4e} J, friction {:.4e} J, rolling {:.3e} J, walls {:.3e} J\n",
        b.time,
        b.kinetic(),
        b.rotational,
        b.gravitational - f.first.gravitational,
        b.elastic(),
        b.normal_damping,
        b.friction,
        b.rolling_resistance,
        b.wall_work
    );
    impact_findings(f, text);
}

fn impact_findings(f: &Findings, text: &mut String) {
    let caught = |i: &Impact| f.sample_times.iter().any(|t| *t >= i.start && *t <= i.end);
    let seen = f.impacts.iter().filter(|i| caught(i)).count();
    let mut durations: Vec<f64> = f.impacts.iter().map(|i| i.duration).collect();
    durations.sort_by(f64::total_cmp);
    let peak = f
        .impacts
        .iter()
        .map(|i| i.peak_normal_force)
        .fold(0.0, f64::max);
    let above = f
        .impacts
        .iter()
        .filter(|i| i.peak_normal_force > f.largest_sampled_force)
        .count();
    let short = f
        .impacts
        .iter()
        .filter(|i| i.duration < f.contact_interval)
        .count();
    let _ = writeln!(
        text,
        "Impact log vs contacts sampled every {} s ({} samples, {} records):\n",
        f.contact_interval,
        f.sample_times.len(),
        f.sampled_records
    );
    let _ = writeln!(
        text,
        "- impacts logged: {} ({} ended, {} open at the end); seen by at least one sample: {}; missed by every sample: {}",
        f.impacts.len(),
        f.impacts.iter().filter(|i| i.ended).count(),
        f.impacts.iter().filter(|i| !i.ended).count(),
        seen,
        f.impacts.len() - seen
    );
    for (kind, wall) in [("rod-rod", false), ("rod-wall", true)] {
        let of_kind = || {
            f.impacts
                .iter()
                .filter(move |i| matches!(i.other, Partner::Wall(_)) == wall)
        };
        let _ = writeln!(
            text,
            "- {kind}: {} impacts, {} missed by every sample",
            of_kind().count(),
            of_kind().filter(|i| !caught(i)).count()
        );
    }
    let _ = writeln!(
        text,
        "- shorter than the sample interval: {short}; shortest durations (s): {}",
        durations
            .iter()
            .take(5)
            .map(|d| format!("{d:.3e}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = writeln!(
        text,
        "- largest peak normal force in the log {peak:.4} N vs largest sampled normal force {:.4} N ({:.1}x); impacts peaking above every sample: {above}\n",
        f.largest_sampled_force,
        peak / f.largest_sampled_force
    );
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = PathBuf::from(
        args.first()
            .map(String::as_str)
            .unwrap_or("validation/report/energy_balance"),
    );
    let scenes: Vec<PathBuf> = if args.len() > 1 {
        args[1..].iter().map(PathBuf::from).collect()
    } else {
        ["scenes/chute_brass_a.json", "scenes/chute_acrylic_a.json"]
            .iter()
            .map(PathBuf::from)
            .collect()
    };
    let mut text = String::from("# Energy balance and impact log of the chute runs\n\n");
    text.push_str("Written by `cargo run --release --example energy_balance`.\n\n");
    let mut failed = false;
    for scene in &scenes {
        let findings = run(scene, &out)?;
        failed |= findings.every_step.ratio().is_nan() || findings.every_step.ratio() > 0.01;
        report(&findings, &mut text);
    }
    print!("{text}");
    write_atomic(&out.join("results.md"), |w| w.write_all(text.as_bytes()))?;
    if failed {
        return Err("an energy balance did not close within 1%".into());
    }
    Ok(())
}
