//! The paper's chute sweep, measured: does the initial arrangement move the rods more than
//! the material or the contact parameters (μ, e)? Reads a finished run of
//! `sweeps/chute_paper.json` and writes into OUT:
//!
//! - `manifest.csv`, `timings.csv`, `spread.md`: the sweep's own files, copied;
//! - `x_by_arrangement.png`: x(t) of each free rod in every variant, coloured by arrangement
//!   (brass solid, acrylic dashed): the width of a colour's bundle is the spread over the
//!   material and (μ, e), the distance between colours the spread over the arrangements;
//! - `spread_of_x.png`, `spread_of_travel.png`: for each free rod, the standard deviation of
//!   x(t), and of the distance travelled x(t) - x(0), along each axis of the design
//!   (arrangement, material, (μ, e) sample point), the others held fixed;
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

    // Spread along each axis at each time, of x and of the distance travelled x - x(0) (the
    // arrangements start the rods at different x, which alone spreads x over them).
    let travelled = {
        let mut c = collected.clone();
        let index = |name: &str| plan.def.metrics.iter().position(|m| m.name == name);
        for row in &mut c.rows {
            let original = row.metrics.clone();
            for (k, m) in plan.def.metrics.iter().enumerate() {
                let Some((rod, _)) = m.name.strip_prefix('x').and_then(|r| r.split_once('@'))
                else {
                    continue;
                };
                let start = index(&format!("x{rod}@0")).and_then(|j| original[j]);
                row.metrics[k] = original[k].zip(start).map(|(x, x0)| x - x0);
            }
        }
        c
    };
    let spreads = spread::spread(&plan, &collected);
    let spreads_travelled = spread::spread(&plan, &travelled);
    let times = [0.1, 0.2, 0.3, 0.4, 0.5];
    let mut table = String::from(
        "| rod | t (s) | x: sd over arrangement | x: sd over material | x: sd over (μ, e) | x - x(0): sd over arrangement | x - x(0): sd over material | x - x(0): sd over (μ, e) | x - x(0): arrangement / (μ, e) |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    let (mut ratios, mut over_material) = (Vec::new(), Vec::new());
    let mut panel_sets = [Vec::new(), Vec::new()];
    for rod in 0..FREE_RODS {
        let mut rows_of_table = vec![String::new(); times.len()];
        for (which, sp) in [&spreads, &spreads_travelled].into_iter().enumerate() {
            let mut lines: Vec<Series> = plan
                .groups
                .iter()
                .enumerate()
                .map(|(g, name)| Series {
                    label: format!("sd over {}", if name == "sample" { "(μ, e)" } else { name }),
                    points: Vec::new(),
                    color: palette(g),
                    dashed: false,
                })
                .collect();
            for (i, t) in times.iter().enumerate() {
                let name = format!("x{rod}@{t}");
                let s = sp
                    .iter()
                    .find(|s| s.metric == name)
                    .ok_or(format!("no metric {name}"))?;
                let sd: Vec<f64> = s
                    .by_axis
                    .iter()
                    .map(|a| a.map_or(f64::NAN, |(v, _)| v * 1e3))
                    .collect();
                for (g, line) in lines.iter_mut().enumerate() {
                    line.points.push((*t, sd[g]));
                }
                rows_of_table[i]
                    .push_str(&format!(" {:.1} | {:.2} | {:.1} |", sd[0], sd[1], sd[2]));
                if which == 1 {
                    ratios.push(sd[0] / sd[2]);
                    over_material.push(sd[0] / sd[1]);
                    rows_of_table[i].push_str(&format!(" {:.1} |", sd[0] / sd[2]));
                }
            }
            panel_sets[which].push((format!("rod {rod}"), lines));
        }
        for (t, cells) in times.iter().zip(rows_of_table) {
            table.push_str(&format!("| {rod} | {t} |{cells}\n"));
        }
    }
    for (which, (file, what)) in [
        ("spread_of_x.png", "x"),
        ("spread_of_travel.png", "x - x(0)"),
    ]
    .iter()
    .enumerate()
    {
        plot_panels(
            &out.join(file),
            &format!("spread of {what} along each axis of the design, the other axes held fixed"),
            "time t (s)",
            &format!("standard deviation of {what} (mm)"),
            &panel_sets[which],
        )?;
    }
    let later: Vec<f64> = ratios
        .chunks(times.len())
        .flat_map(|c| c[2..].to_vec())
        .collect();
    let above = later.iter().filter(|r| **r > 1.0).count();
    let later_material: Vec<f64> = over_material
        .chunks(times.len())
        .flat_map(|c| c[2..].to_vec())
        .collect();
    let above_material = later_material.iter().filter(|r| **r > 1.0).count();
    let least_material = later_material.iter().copied().fold(f64::INFINITY, f64::min);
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
         Standard deviation (mm) of each free rod's x, and of the distance it has travelled \
         x - x(0), along each axis of the design, the other two held fixed (root mean square over \
         their combinations; `spread.md` has every metric, in m):\n\n{table}\n\
         From t = 0.3 s on (after the first impacts), the arrangement moves the distance travelled \
         more than the material does in {above_material} of {m} rod-times (by a factor of \
         {least_material:.1} at least), and more than (μ, e) over their ranges do in {above} of \
         {m}.\n",
        n = plan.variants.len() / 6,
        v = plan.variants.len(),
        m = later.len(),
    );
    write_atomic(&out.join("results.md"), |w| w.write_all(md.as_bytes()))?;
    println!("{}", out.display());
    Ok(())
}
