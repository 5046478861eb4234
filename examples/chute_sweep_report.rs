//! The paper's chute sweep, measured: does the initial arrangement move the rods more than
//! the material or the contact parameters (μ, e)? Reads a finished run of
//! `sweeps/chute_paper.json` and writes into OUT:
//!
//! - `manifest.csv`, `timings.csv`, `spread.md`: the sweep's own files, copied;
//! - `x_by_arrangement.png`: x(t) of each free rod in every variant, coloured by arrangement
//!   (brass solid, acrylic dashed): the width of a colour's bundle is the spread over the
//!   material and (μ, e), the distance between colours the spread over the arrangements;
//! - `spread_over_time.png`: for each free rod, the standard deviation of x(t) along each axis
//!   of the design (arrangement, material, (μ, e) sample point), the others held fixed;
//! - `results.md`: the same numbers as a table, with the ratio arrangement / (μ, e).
//!
//! Run it as:
//!
//!     cargo run --release --bin rapier-rods -- sweep sweeps/chute_paper.json --out SWEEP_DIR
//!     cargo run --release --example chute_sweep_report -- SWEEP_DIR docs/sweep_results/chute_paper

use rapier_rods::app::output::{palette, plot_panels, write_atomic, Series};
use rapier_rods::app::sweep::metrics::{Trajectory, TrajectoryColumns};
use rapier_rods::app::sweep::{folder, load_plan, manifest, spread};
use std::path::{Path, PathBuf};

const FREE_RODS: usize = 4;

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let usage = "usage: chute_sweep_report SWEEP_DIR OUT_DIR";
    let dir = PathBuf::from(args.next().ok_or(usage)?);
    let out = PathBuf::from(args.next().ok_or(usage)?);
    let sweep_file = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/chute_paper.json");
    let plan = load_plan(&sweep_file)?;
    let collected = manifest::collect(&plan, &dir);
    if let Some(row) = collected.first_problem() {
        return Err(format!(
            "{} is {} ({}): finish the sweep first",
            row.id, row.status, row.error
        )
        .into());
    }
    std::fs::create_dir_all(&out)?;
    for f in [manifest::MANIFEST, manifest::TIMINGS, spread::SPREAD] {
        let bytes = std::fs::read(dir.join(f))?;
        write_atomic(&out.join(f), |w| w.write_all(&bytes))?;
    }
    let column = |name: &str| {
        plan.columns
            .iter()
            .position(|c| c == name)
            .ok_or(format!("no column {name}"))
    };
    let (arr, mat) = (column("arrangement")?, column("material")?);
    let arrangements = ["A", "B", "C"];

    // x(t) of every variant.
    let mut panels: Vec<(String, Vec<Series>)> = (0..FREE_RODS)
        .map(|r| (format!("rod {r}"), Vec::new()))
        .collect();
    let cols = vec!["x_m".to_string()];
    for (v, row) in plan.variants.iter().zip(&collected.rows) {
        let path = folder::variant_dir(&dir, &v.id)
            .join(folder::RUN)
            .join("trajectory.csv");
        let t = Trajectory::read(&path, &TrajectoryColumns::default(), &cols)?;
        let a = arrangements
            .iter()
            .position(|x| *x == row.params[arr])
            .ok_or("arrangement")?;
        let acrylic = row.params[mat] == "acrylic";
        let first_of_kind = plan
            .variants
            .iter()
            .zip(&collected.rows)
            .position(|(_, r)| {
                r.params[arr] == row.params[arr] && r.params[mat] == row.params[mat]
            })
            == plan.variants.iter().position(|w| w.id == v.id);
        for (rod, panel) in panels.iter_mut().enumerate() {
            let (ts, xs) = t.series(rod, "x_m")?;
            panel.1.push(Series {
                label: if first_of_kind {
                    format!("{} {}", row.params[arr], row.params[mat])
                } else {
                    String::new()
                },
                points: ts.iter().zip(xs).map(|(t, x)| (*t, x * 1e3)).collect(),
                color: palette(a),
                dashed: acrylic,
            });
        }
    }
    plot_panels(
        &out.join("x_by_arrangement.png"),
        "x(t) of the free rods in all 48 variants: colour = arrangement, solid brass, dashed acrylic",
        "time t (s)",
        "x down the chute (mm)",
        &panels,
    )?;

    // Spread along each axis at each time.
    let spreads = spread::spread(&plan, &collected);
    let groups = &plan.groups;
    let times = [0.1, 0.2, 0.3, 0.4, 0.5];
    let mut panels = Vec::new();
    let mut table = String::from(
        "| rod | t (s) | sd over arrangement (mm) | sd over material (mm) | sd over (μ, e) (mm) | arrangement / (μ, e) |\n|---|---:|---:|---:|---:|---:|\n",
    );
    let mut ratios = Vec::new();
    for rod in 0..FREE_RODS {
        let mut lines: Vec<Series> = groups
            .iter()
            .enumerate()
            .map(|(g, name)| Series {
                label: format!("sd over {}", if name == "sample" { "(μ, e)" } else { name }),
                points: Vec::new(),
                color: palette(g),
                dashed: false,
            })
            .collect();
        for t in times {
            let name = format!("x{rod}@{t}");
            let s = spreads
                .iter()
                .find(|s| s.metric == name)
                .ok_or(format!("no metric {name}"))?;
            let sd: Vec<f64> = s
                .by_axis
                .iter()
                .map(|a| a.map_or(f64::NAN, |(v, _)| v * 1e3))
                .collect();
            for (g, line) in lines.iter_mut().enumerate() {
                line.points.push((t, sd[g]));
            }
            let ratio = sd[0] / sd[2];
            ratios.push(ratio);
            table.push_str(&format!(
                "| {rod} | {t} | {:.1} | {:.1} | {:.1} | {:.1} |\n",
                sd[0], sd[1], sd[2], ratio
            ));
        }
        panels.push((format!("rod {rod}"), lines));
    }
    plot_panels(
        &out.join("spread_over_time.png"),
        "spread of x(t) along each axis of the design, the others held fixed",
        "time t (s)",
        "standard deviation of x (mm)",
        &panels,
    )?;
    let later: Vec<f64> = ratios
        .chunks(times.len())
        .flat_map(|c| c[2..].to_vec())
        .collect();
    let above = later.iter().filter(|r| **r > 1.0).count();
    let total: f64 = collected
        .rows
        .iter()
        .filter_map(|r| r.marker.as_ref().map(|m| m.wall_time_s))
        .sum();
    let md = format!(
        "# The paper's chute, swept\n\n`sweeps/chute_paper.json`: the three arrangements x brass and \
         acrylic x {n} Latin-hypercube points of (μ, e) in [0.2, 0.4] x [0.4, 0.8], μ and e set on \
         every pair (rod-chute and rod-rod), 0.5 s of the chute each (the paper's 0.6 s shortened: \
         every rod has reached the gate by then), {v} runs ({total:.0} s of run time).\n\n\
         Standard deviation of each free rod's x along each axis of the design, the other two held \
         fixed (root mean square over their combinations; `spread.md` has every metric):\n\n{table}\n\
         From t = 0.3 s on (after the first impacts), the arrangement moves x more than (μ, e) in \
         {above} of {m} rod-times.\n",
        n = plan.variants.len() / 6,
        v = plan.variants.len(),
        m = later.len(),
    );
    write_atomic(&out.join("results.md"), |w| w.write_all(md.as_bytes()))?;
    println!("{}", out.display());
    Ok(())
}
