//! Case 1: random packing of rods against aspect ratio (issue 10).
//!
//! Rods of radius 1 mm are inserted at random (isotropic axes, dilute) in a tall box of five
//! walls, fall under gravity and settle; the volume fraction and the coordination are read in a
//! core box at least L/2 + r + D from the side walls and the floor, and from the top of the bed
//! as it would be at the frictionless reference fraction plus 0.06 (so that a packing denser than
//! the reference still has its surface above the core).

use super::common::{last, mean_sd, run_variant, set_step_fraction, write};
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::path::Path;

/// Rod radius (m).
pub const RADIUS: f64 = 1e-3;
/// Rod diameter (m).
pub const DIAMETER: f64 = 2.0 * RADIUS;
/// Settling time after the fall (s).
const SETTLE: f64 = 0.3;

/// One packing run.
#[derive(Clone, Copy, Debug)]
pub struct Variant {
    /// L/D.
    pub aspect: f64,
    /// Insertion seed.
    pub seed: u64,
    /// Rod-rod and rod-wall friction.
    pub friction: f64,
    /// Factor on the case's reduced Young's modulus.
    pub modulus_factor: f64,
    /// Rods.
    pub count: usize,
}

impl Variant {
    /// Folder name.
    pub fn id(&self) -> String {
        format!(
            "ld{}_mu{}_e{}_n{}_s{}",
            self.aspect, self.friction, self.modulus_factor, self.count, self.seed
        )
    }
}

/// The frictionless reference used to size the box (and compared in the report): see
/// `validation/bulk_packing/README.md` for the sources.
pub fn sizing_fraction(aspect: f64) -> f64 {
    // spheres RCP, near the maximum, then falling as the random contact equation's regime starts
    let table = [
        (0.0, 0.64),
        (0.5, 0.72),
        (1.0, 0.70),
        (2.0, 0.66),
        (4.0, 0.56),
        (8.0, 0.44),
    ];
    interpolate(&table, aspect)
}

fn interpolate(table: &[(f64, f64)], x: f64) -> f64 {
    for w in table.windows(2) {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        if x <= x1 {
            return y0 + (y1 - y0) * ((x - x0) / (x1 - x0)).clamp(0.0, 1.0);
        }
    }
    table.last().expect("table").1
}

/// Rod volume (m³).
pub fn rod_volume(aspect: f64) -> f64 {
    let l = aspect * DIAMETER;
    std::f64::consts::PI * RADIUS * RADIUS * (l + 4.0 / 3.0 * RADIUS)
}

/// The box, the insertion region and the core of a variant.
pub struct Geometry {
    /// Box side (m).
    pub side: f64,
    /// Height of the insertion region (m).
    pub insert_height: f64,
    /// Core box: min and max corners (m).
    pub core: ([f64; 3], [f64; 3]),
    /// Simulated time (s).
    pub duration: f64,
    /// Speed at the end of the fall from the top of the insertion region (m/s).
    pub impact_speed: f64,
}

/// The geometry of `v`: a bed about as tall as wide at the reference fraction.
pub fn geometry(v: &Variant) -> Geometry {
    let length = v.aspect * DIAMETER;
    let margin = 0.5 * length + RADIUS + DIAMETER;
    let phi = sizing_fraction(v.aspect);
    let solid = v.count as f64 * rod_volume(v.aspect);
    let side = (solid / phi).cbrt().max(2.0 * margin + 8.0 * DIAMETER);
    let bed_dense = solid / ((phi + 0.06) * side * side);
    let insert_fraction = if v.aspect <= 2.0 {
        0.2
    } else if v.aspect <= 4.0 {
        0.15
    } else {
        0.1
    };
    let insert_height = solid / (insert_fraction * side * side);
    let g = 9.80665;
    let fall = (2.0 * insert_height / g).sqrt();
    Geometry {
        side,
        insert_height,
        core: (
            [margin, margin, margin],
            [side - margin, side - margin, bed_dense - margin],
        ),
        duration: fall + SETTLE,
        impact_speed: g * fall,
    }
}

/// The scene of `v`, from the shipped scene `base` (materials, pair, modulus scale, output).
pub fn scene(base: &Value, v: &Variant) -> Result<Value, String> {
    let g = geometry(v);
    let mut s = base.clone();
    let s_side = g.side;
    s["name"] = json!(format!(
        "random packing, L/D = {}, mu = {}, E x {}, seed {}",
        v.aspect, v.friction, v.modulus_factor, v.seed
    ));
    let scale = base["young_modulus_scale"]
        .as_f64()
        .ok_or("base: young_modulus_scale")?;
    s["young_modulus_scale"] = json!(scale * v.modulus_factor);
    s["pairs"]["default"]["friction"] = json!(v.friction);
    s["walls"] = json!([
        { "point": [0, 0, 0], "normal": [0, 0, 1], "material": "glass" },
        { "point": [0, 0, 0], "normal": [1, 0, 0], "material": "glass" },
        { "point": [s_side, 0, 0], "normal": [-1, 0, 0], "material": "glass" },
        { "point": [0, 0, 0], "normal": [0, 1, 0], "material": "glass" },
        { "point": [0, s_side, 0], "normal": [0, -1, 0], "material": "glass" }
    ]);
    let insert = &mut s["insert"][0];
    insert["region"] =
        json!({ "box": { "min": [0, 0, 0], "max": [s_side, s_side, g.insert_height] } });
    insert["count"] = json!(v.count);
    insert["seed"] = json!(v.seed);
    insert["rods"]["radius"] = json!(RADIUS);
    insert["rods"]["length"] = json!(v.aspect * DIAMETER);
    s["measure"][0]["region"] = json!({ "box": { "min": g.core.0, "max": g.core.1 } });
    // the exact volume inside is costly: sample every 0.05 s (the last sample is what counts)
    s["measure"][0]["interval"] = json!(0.05);
    s["duration"] = json!(g.duration);
    s["impact_speed"] = json!(g.impact_speed);
    s["output"] = json!({
        "sample_interval": g.duration, "contact_interval": g.duration, "vtk_interval": g.duration
    });
    set_step_fraction(&mut s, 0.1)?;
    Ok(s)
}

/// The mean |sin γ| over the pairs of rods with their centres in the core (γ the angle between
/// their axes), from the run's `packing.csv`: what the random contact equation's excluded
/// volume averages (π/4 for isotropic axes, 2/π for axes isotropic in a plane).
fn mean_sin_gamma(packing: &Path, core: ([f64; 3], [f64; 3])) -> Result<f64, String> {
    let text =
        std::fs::read_to_string(packing).map_err(|e| format!("{}: {e}", packing.display()))?;
    let inside = |c: &[f64]| (0..3).all(|k| c[k] >= core.0[k] && c[k] <= core.1[k]);
    let axes: Vec<[f64; 3]> = text
        .lines()
        .skip(1)
        .filter_map(|l| {
            let c: Vec<f64> = l
                .split(',')
                .take(6)
                .filter_map(|x| x.parse().ok())
                .collect();
            (c.len() == 6 && inside(&c)).then(|| {
                let n = (c[3] * c[3] + c[4] * c[4] + c[5] * c[5]).sqrt();
                [c[3] / n, c[4] / n, c[5] / n]
            })
        })
        .collect();
    let (mut sum, mut pairs) = (0.0, 0u64);
    for i in 0..axes.len() {
        for j in i + 1..axes.len() {
            let (a, b) = (axes[i], axes[j]);
            let dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
            sum += (1.0 - dot * dot).max(0.0).sqrt();
            pairs += 1;
        }
    }
    Ok(sum / pairs.max(1) as f64)
}

/// The volume fraction in the core with its top brought down to L/2 + r + D below the bed's
/// surface as it settled (the 99th percentile of the rods' centre heights plus r), where the
/// scene's core (sized on a reference fraction) reaches higher: (fraction, top of that core).
fn surface_core_fraction(packing: &Path, v: &Variant) -> Result<(f64, f64), String> {
    use rapier_rods::app::measure::{volume_fraction, RodState};
    use rapier_rods::app::region::Region;
    use rapier_rods::contact::geometry::RodAxis;
    let rods = rapier_rods::app::packing::read_packing(packing).map_err(|e| e.to_string())?;
    let mut heights: Vec<f64> = rods.iter().map(|r| r.position.z).collect();
    heights.sort_by(f64::total_cmp);
    let surface = heights[(0.99 * (heights.len() - 1) as f64) as usize] + RADIUS;
    let margin = 0.5 * v.aspect * DIAMETER + RADIUS + DIAMETER;
    let core = geometry(v).core;
    let top = core.1[2].min(surface - margin);
    let states: Vec<RodState> = rods
        .iter()
        .enumerate()
        .map(|(index, r)| RodState {
            index,
            axis: RodAxis {
                center: r.position,
                axis: r.axis,
                half_length: 0.5 * r.length,
                radius: r.radius,
            },
            mass: 0.0,
            inertia: (0.0, 0.0),
            linvel: r.velocity,
            angvel: r.angular_velocity,
        })
        .collect();
    let region = Region::Box {
        min: core.0,
        max: [core.1[0], core.1[1], top],
    };
    Ok((volume_fraction(&states, &region).0, top))
}

/// One result row.
pub struct Row {
    v: Variant,
    phi: f64,
    coordination: f64,
    s2: f64,
    mean_sin_gamma: f64,
    surface_core_phi: f64,
    surface_core_top: f64,
    rods_in_core: f64,
    kinetic_per_rod_mgd: f64,
    time_step: f64,
    steps: f64,
    wall_s: f64,
}

/// The variants of the case, in the order they run: the whole frictionless curve at one seed;
/// at L/D = 2 the other seeds, the modulus halved and doubled and friction; then the other
/// seeds and friction at every L/D, and the modulus again at the other seeds.
pub fn variants(quick: bool) -> Vec<Variant> {
    let aspects = [0.0, 0.5, 1.0, 2.0, 4.0, 8.0];
    let base = Variant {
        aspect: 2.0,
        seed: 1,
        friction: 0.0,
        modulus_factor: 1.0,
        count: 2000,
    };
    if quick {
        return vec![Variant { count: 300, ..base }];
    }
    let others = || aspects.iter().copied().filter(|&a| a != 2.0);
    let mut out: Vec<Variant> = aspects
        .iter()
        .map(|&aspect| Variant { aspect, ..base })
        .collect();
    out.extend((2..=3).map(|seed| Variant { seed, ..base }));
    out.extend([0.5, 2.0].map(|modulus_factor| Variant {
        modulus_factor,
        ..base
    }));
    out.push(Variant {
        friction: 0.5,
        ..base
    });
    for seed in 2..=3 {
        out.extend(others().map(|aspect| Variant {
            aspect,
            seed,
            ..base
        }));
    }
    out.extend(others().map(|aspect| Variant {
        aspect,
        friction: 0.5,
        ..base
    }));
    for modulus_factor in [0.5, 2.0] {
        out.extend((2..=3).map(|seed| Variant {
            modulus_factor,
            seed,
            ..base
        }));
    }
    // towards the hard limit
    out.push(Variant {
        modulus_factor: 4.0,
        ..base
    });
    out
}

/// Runs the case's variants under `work` and writes `results.csv` into `results`.
pub fn run(base_path: &Path, work: &Path, results: &Path, quick: bool) -> Result<(), String> {
    let base: Value = serde_json::from_str(
        &std::fs::read_to_string(base_path).map_err(|e| format!("{}: {e}", base_path.display()))?,
    )
    .map_err(|e| e.to_string())?;
    let mut rows = Vec::new();
    for v in variants(quick) {
        let s = scene(&base, &v)?;
        let Some(out) = run_variant(&work.join(v.id()), &s)? else {
            continue;
        };
        let end = last(&out.bulk, "core").ok_or("no core measurement")?;
        let f = |x: &Value, k: &str| x[k].as_f64().unwrap_or(f64::NAN);
        let mass = 2500.0 * rod_volume(v.aspect);
        let surface = surface_core_fraction(&out.run_dir.join("packing.csv"), &v)?;
        let row = Row {
            v,
            phi: f(end, "volume_fraction"),
            coordination: f(end, "coordination"),
            s2: f(end, "s2"),
            mean_sin_gamma: mean_sin_gamma(&out.run_dir.join("packing.csv"), geometry(&v).core)?,
            surface_core_phi: surface.0,
            surface_core_top: surface.1,
            rods_in_core: f(end, "rods"),
            kinetic_per_rod_mgd: f(end, "kinetic_energy")
                / (f(end, "rods") * mass * 9.80665 * DIAMETER),
            time_step: f(&out.summary, "time_step"),
            steps: f(&out.summary, "steps"),
            wall_s: out.wall_s,
        };
        eprintln!(
            "packing {}: phi {:.4} Z {:.2} S2 {:.3} rods {} KE/(N m g D) {:.1e} dt {:.2e} wall {:.0} s",
            row.v.id(),
            row.phi,
            row.coordination,
            row.s2,
            row.rods_in_core,
            row.kinetic_per_rod_mgd,
            row.time_step,
            row.wall_s
        );
        rows.push(row);
        write(&results.join("results.csv"), &csv(&rows));
    }
    summarise(&rows);
    Ok(())
}

fn csv(rows: &[Row]) -> String {
    let mut t = String::from(
        "aspect,seed,friction,modulus_factor,count,volume_fraction,coordination,s2,mean_sin_gamma,volume_fraction_below_surface,core_top_below_surface_m,rods_in_core,kinetic_per_rod_mgd,time_step,steps,wall_s\n",
    );
    for r in rows {
        let _ = writeln!(
            t,
            "{},{},{},{},{},{},{},{},{},{},{},{},{:e},{:e},{},{:.1}",
            r.v.aspect,
            r.v.seed,
            r.v.friction,
            r.v.modulus_factor,
            r.v.count,
            r.phi,
            r.coordination,
            r.s2,
            r.mean_sin_gamma,
            r.surface_core_phi,
            r.surface_core_top,
            r.rods_in_core,
            r.kinetic_per_rod_mgd,
            r.time_step,
            r.steps,
            r.wall_s
        );
    }
    t
}

fn summarise(rows: &[Row]) {
    let mut t = String::new();
    for (friction, factor) in [(0.0, 1.0), (0.0, 0.5), (0.0, 2.0), (0.0, 4.0), (0.5, 1.0)] {
        for aspect in [0.0, 0.5, 1.0, 2.0, 4.0, 8.0] {
            let phis: Vec<f64> = rows
                .iter()
                .filter(|r| {
                    r.v.aspect == aspect && r.v.friction == friction && r.v.modulus_factor == factor
                })
                .map(|r| r.phi)
                .collect();
            if phis.is_empty() {
                continue;
            }
            let (m, sd) = mean_sd(&phis);
            let _ = writeln!(
                t,
                "mu {friction} E x{factor} L/D {aspect}: phi {m:.4} +- {sd:.4} ({} runs)",
                phis.len()
            );
        }
    }
    eprint!("{t}");
}
