//! Case 6: rods in a closed box without gravity, elastic (e = 1) and frictionless: total
//! energy drift, which patterns occur, and how much the normal force of a contact jumps
//! between steps where its pattern changes and where it does not.

use super::{num, series, CaseReport, Check, Ctx, Rng, Row};
use rapier_rods::contact::geometry::{closest_axis_parameters, RodAxis};
use rapier_rods::contact::Junctions;
use rapier_rods::prelude::*;
use std::collections::HashMap;

/// Rod radius and cylinder length (m): the benchmark's small acrylic rods.
const R: f64 = 1e-3;
const LEN: f64 = 8e-3;

fn key(c: &ContactRecord) -> ((u32, u32), (u32, u32)) {
    let (a, b) = (
        c.collider1.0.into_raw_parts(),
        c.collider2.0.into_raw_parts(),
    );
    if a <= b {
        (a, b)
    } else {
        (b, a)
    }
}

/// A contact's history during one episode (from first touch to separation).
#[derive(Default)]
struct Episode {
    last: Option<(ContactPattern, f64)>,
    peak: f64,
    /// Patterns met during the episode.
    seen: [bool; 6],
    /// (|ΔF| between consecutive steps, whether the pattern changed)
    jumps: Vec<(f64, bool)>,
}

/// Random rods in a cube of side `side` (m), without overlap (clearance 0.2 r).
pub fn place_for_debug(rng: &mut Rng, n: usize, side: f64) -> Vec<(Vector, Vector)> {
    place(rng, n, side)
}

fn place(rng: &mut Rng, n: usize, side: f64) -> Vec<(Vector, Vector)> {
    let mut rods: Vec<RodAxis> = Vec::new();
    let clearance = 0.2 * R;
    let mut tries = 0;
    while rods.len() < n {
        tries += 1;
        assert!(tries < 1_000_000, "cannot place {n} rods in the box");
        let [ax, ay, az] = rng.unit();
        let axis = Vector::new(ax, ay, az);
        let c = Vector::new(
            rng.range(0.0, side),
            rng.range(0.0, side),
            rng.range(0.0, side),
        );
        let cand = RodAxis {
            center: c,
            axis,
            half_length: 0.5 * LEN,
            radius: R,
        };
        let ends = [cand.point(-0.5 * LEN), cand.point(0.5 * LEN)];
        let inside = ends
            .iter()
            .all(|p| (0..3).all(|i| p[i] > R + clearance && p[i] < side - R - clearance));
        if !inside {
            continue;
        }
        let free = rods.iter().all(|o| {
            let (s, t) = closest_axis_parameters(&cand, o);
            (cand.point(s) - o.point(t)).length() > 2.0 * R + clearance
        });
        if free {
            rods.push(cand);
        }
    }
    rods.iter().map(|r| (r.center, r.axis)).collect()
}

/// Runs the case: the same box under the paper's junctions and under the blended ones.
pub fn run(ctx: &Ctx) -> CaseReport {
    let mut rep = CaseReport::new(
        "energy_switches",
        "Rods in a closed box, e = 1, μ = 0: energy drift under the paper's pattern switches and the blended junctions, patterns met, force jumps",
    );
    let mut curves = Vec::new();
    for (i, (junctions, name, bound)) in [
        (Junctions::Paper, "paper switches", None),
        (Junctions::Blended, "blended junctions", Some(0.005)),
    ]
    .into_iter()
    .enumerate()
    {
        let points = simulate(ctx, junctions, name, bound, &mut rep);
        curves.push(series(name, i, false, points));
    }
    rep.plot(
        ctx,
        "energy_switches.png",
        "Relative change of the total energy (kinetic + elastic) of the rods in the box against time, under the paper's pattern switches and under the blended junctions.",
        ("Rods in a closed box, e = 1, μ = 0", "time t (ms)", "(E - E0)/E0 (%)"),
        &curves,
    );
    rep
}

/// One run of the box; its rows go into `rep` labelled `name`, the drift gated by `bound`
/// (report only if `None`); returns the energy curve.
fn simulate(
    ctx: &Ctx,
    junctions: Junctions,
    name: &str,
    bound: Option<f64>,
    rep: &mut CaseReport,
) -> Vec<(f64, f64)> {
    let (n, duration, side) = if ctx.fast {
        (20, 0.02, 0.018)
    } else {
        (50, 0.1, 0.025)
    };
    let mut materials = MaterialSet::paper();
    materials
        .set_default_pair(PairProperties::new(0.0, 1.0))
        .unwrap();
    let acrylic = materials.id("acrylic").unwrap();
    let abs = materials.id("abs").unwrap();
    let mut w = RodWorld::with_settings(
        materials,
        DemSettings {
            junctions,
            ..Default::default()
        },
    )
    .unwrap();
    w.set_gravity(Vector::ZERO).unwrap();
    for i in 0..3 {
        let mut nrm = Vector::ZERO;
        nrm[i] = 1.0;
        w.insert_wall(WallBuilder::plane(Vector::ZERO, nrm, abs))
            .unwrap();
        w.insert_wall(WallBuilder::plane(nrm * side, -nrm, abs))
            .unwrap();
    }
    let mut rng = Rng::new(20_240_604);
    for (c, a) in place(&mut rng, n, side) {
        let [vx, vy, vz] = rng.unit();
        w.insert_rod(
            RodBuilder::new(R, LEN, acrylic)
                .axis(a)
                .translation(c)
                .linvel(Vector::new(vx, vy, vz) * 0.5),
        )
        .unwrap();
    }
    let dt = w.use_auto_time_step().unwrap();
    let e0 = w.kinetic_energy();
    let mut episodes: HashMap<_, Episode> = HashMap::new();
    let mut steps_per_pattern = [0usize; 6];
    let mut episodes_per_pattern = [0usize; 6];
    let mut switches: HashMap<(ContactPattern, ContactPattern), usize> = HashMap::new();
    let (mut max_switch, mut max_same, mut max_switch_raw, mut max_same_raw) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut drift = 0.0f64;
    let mut energy_pts = Vec::new();
    let sample_every = ((duration / dt) as usize / 400).max(1);
    let mut step = 0usize;
    let finish = |ep: Episode, max_switch: &mut f64, max_same: &mut f64| {
        if ep.peak > 0.0 {
            for (j, sw) in ep.jumps {
                let r = j / ep.peak;
                if sw {
                    *max_switch = max_switch.max(r);
                } else {
                    *max_same = max_same.max(r);
                }
            }
        }
    };
    let mut e_prev = e0;
    let (mut de_switch, mut de_other, mut de_onset, mut de_shared) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut de_by_switch: HashMap<(ContactPattern, ContactPattern), f64> = HashMap::new();
    let mut drift_without_switches = 0.0f64;
    while w.time() < duration - 1e-12 {
        w.step();
        step += 1;
        let mut switched_now: Option<(ContactPattern, ContactPattern)> = None;
        let mut onset_now = false;
        // a rod on a wall loaded both along its generator and on a cap (the shared regime)
        let shared_now = w.contacts().iter().any(|c| {
            c.pattern().is_wall()
                && c.forces.line_force > 0.0
                && c.forces.line_force < c.forces.normal_force
        });
        let mut seen = Vec::with_capacity(w.contacts().len());
        for c in w.contacts() {
            let k = key(c);
            seen.push(k);
            let (p, f) = (c.pattern(), c.forces.normal_force);
            steps_per_pattern[p.index()] += 1;
            let ep = episodes.entry(k).or_default();
            if let Some((p0, f0)) = ep.last {
                let sw = p0 != p;
                ep.jumps.push(((f - f0).abs(), sw));
                let raw = (f - f0).abs() / f.max(f0).max(1e-300);
                if sw {
                    switched_now = Some((p0, p));
                    *switches.entry((p0, p)).or_default() += 1;
                    max_switch_raw = max_switch_raw.max(raw);
                } else {
                    max_same_raw = max_same_raw.max(raw);
                }
            } else {
                onset_now = true;
            }
            if !ep.seen[p.index()] {
                ep.seen[p.index()] = true;
                episodes_per_pattern[p.index()] += 1;
            }
            ep.peak = ep.peak.max(f);
            ep.last = Some((p, f));
        }
        let ended: Vec<_> = episodes
            .keys()
            .filter(|k| !seen.contains(k))
            .copied()
            .collect();
        if !ended.is_empty() {
            onset_now = true;
        }
        for k in ended {
            if let Some(ep) = episodes.remove(&k) {
                finish(ep, &mut max_switch, &mut max_same);
            }
        }
        let e = w.kinetic_energy() + w.elastic_energy();
        drift = drift.max((e - e0).abs() / e0);
        if let Some(kind) = switched_now {
            de_switch += e - e_prev;
            *de_by_switch.entry(kind).or_default() += e - e_prev;
        } else if shared_now {
            de_shared += e - e_prev;
        } else if onset_now {
            de_onset += e - e_prev;
        } else {
            de_other += e - e_prev;
        }
        e_prev = e;
        drift_without_switches = drift_without_switches.max((e - de_switch - e0).abs() / e0);
        if step % sample_every == 0 {
            energy_pts.push((w.time() * 1e3, (e / e0 - 1.0) * 100.0));
        }
    }
    for (_, ep) in episodes.drain() {
        finish(ep, &mut max_switch, &mut max_same);
    }
    let drift_row = format!(
        "{name}: largest |E(t) - E(0)| / E(0) over {} s, E = kinetic + elastic",
        num(duration)
    );
    rep.push(match bound {
        Some(b) => {
            Row::new(drift_row, drift, b, Check::AtMost).src("e = 1, μ = 0: energy conserved")
        }
        None => Row::report(drift_row, drift),
    });
    rep.push(Row::report(
        format!(
            "{name}: {}",
            "same, with the energy change of the steps where a contact changed pattern taken out"
        ),
        drift_without_switches,
    ));
    let e_end = w.kinetic_energy() + w.elastic_energy();
    rep.push(Row::report(
        format!("{name}: {}", "final (E - E(0)) / E(0)"),
        e_end / e0 - 1.0,
    ));
    rep.push(Row::report(
        format!(
            "{name}: {}",
            "energy change summed over steps where a contact changed pattern, / E(0)"
        ),
        de_switch / e0,
    ));
    rep.push(Row::report(
        format!("{name}: {}", "energy change summed over the other steps with a rod on a wall loaded on its generator and a cap at once, / E(0)"),
        de_shared / e0,
    ));
    rep.push(Row::report(
        format!(
            "{name}: {}",
            "energy change summed over the other steps where a contact began or ended, / E(0)"
        ),
        de_onset / e0,
    ));
    rep.push(Row::report(
        format!(
            "{name}: {}",
            "energy change summed over all other steps, / E(0)"
        ),
        de_other / e0,
    ));
    let mut occurred = Vec::new();
    let mut missing = Vec::new();
    for p in ContactPattern::ALL {
        rep.push(Row::report(
            format!("{name}: {}: contacts (episodes)", p.name()),
            episodes_per_pattern[p.index()] as f64,
        ));
        if steps_per_pattern[p.index()] > 0 {
            occurred.push(p.name());
        } else {
            missing.push(p.name());
        }
    }
    rep.push(Row::report(
        format!("{name}: {}", "patterns that occurred (of 6)"),
        occurred.len() as f64,
    ));
    rep.push(Row::report(
        format!(
            "{name}: {}",
            "largest |ΔF| between steps / peak F of the contact, pattern switching"
        ),
        max_switch,
    ));
    rep.push(Row::report(
        format!(
            "{name}: {}",
            "largest |ΔF| between steps / peak F of the contact, same pattern"
        ),
        max_same,
    ));
    rep.push(Row::report(
        format!(
            "{name}: {}",
            "largest |ΔF| / max(F, F_prev), pattern switching"
        ),
        max_switch_raw,
    ));
    rep.push(Row::report(
        format!(
            "{name}: {}",
            "largest |ΔF| / max(F, F_prev), same pattern (includes the first steps of a contact)"
        ),
        max_same_raw,
    ));
    let mut table =
        format!(
        "**{name}.** {n} acrylic rods (r = {} mm, L = {} mm) in an ABS box of side {} mm, speeds 0.5 m/s in \
         random directions, no spin, step {} s, {} s simulated.\n\n\
         Patterns that occurred: {}; not met: {}.\n\n\
         | pattern | contacts | contact-steps |\n|---|---:|---:|\n",
        num(R * 1e3),
        num(LEN * 1e3),
        num(side * 1e3),
        num(dt),
        num(duration),
        if occurred.is_empty() { "none".into() } else { occurred.join(", ") },
        if missing.is_empty() { "none".into() } else { missing.join(", ") },
    );
    for p in ContactPattern::ALL {
        table.push_str(&format!(
            "| {} | {} | {} |\n",
            p.name(),
            episodes_per_pattern[p.index()],
            steps_per_pattern[p.index()]
        ));
    }
    let mut sw: Vec<_> = switches.into_iter().collect();
    sw.sort_by_key(|(k, _)| (k.0.index(), k.1.index()));
    table.push_str(
        "\nPattern changes within a contact, and the change of the total energy in the steps where \
         they happened:\n\n| from | to | times | ΔE / E(0) |\n|---|---|---:|---:|\n",
    );
    for ((a, b), c) in sw {
        table.push_str(&format!(
            "| {} | {} | {c} | {} |\n",
            a.name(),
            b.name(),
            num(de_by_switch.get(&(a, b)).copied().unwrap_or(0.0) / e0)
        ));
    }
    rep.notes.push(table);
    energy_pts
}
