//! Case 3: alignment of rods in the sheared surface layer of a rotating drum (issue 10).
//!
//! Rods fill 40% of a drum turning about y at a constant rate (rolling regime). From the
//! trajectory, in a window after the flow has set in: the rods of the flowing layer (moving
//! faster than `LAYER_SPEED` relative to the drum's rigid rotation) in the central slab (at least
//! one rod length from the end plates); their mean velocity gives the flow direction, their
//! ordering tensor S2 and the director; θ is the angle between the director, projected on the
//! shear plane (flow direction and depth), and the flow direction, as Börzsönyi et al. (2012)
//! measure it. The rigidly turning bulk is measured by the scene's own `measure` entry, in the
//! drum's azimuthal frame.

use super::common::{run_variant, second_half, set_step_fraction, write};
use rapier3d_f64::math::Vector;
use rapier3d_f64::na::{Matrix3, SymmetricEigen, Vector3};
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::path::Path;

const RADIUS: f64 = 1e-3;
const DIAMETER: f64 = 2.0 * RADIUS;
/// Speed relative to the drum's rotation above which a rod is in the flowing layer (m/s).
const LAYER_SPEED: f64 = 0.05;

/// One drum run.
#[derive(Clone, Copy, Debug)]
pub struct Variant {
    /// L/D.
    pub aspect: f64,
    /// Drum rate (rad/s).
    pub omega: f64,
    /// Start of the measuring window (s).
    pub window_start: f64,
    /// Simulated time (s).
    pub duration: f64,
    /// Insertion seed.
    pub seed: u64,
    /// `young_modulus_scale` over the shipped scene's.
    pub modulus_factor: f64,
}

impl Variant {
    /// The folder and series name: L/D and rate, then the seed and modulus when not the
    /// shipped ones.
    fn id(&self) -> String {
        let mut id = format!("ld{}_omega{}", self.aspect, self.omega);
        if self.seed != 1 {
            id.push_str(&format!("_seed{}", self.seed));
        }
        if self.modulus_factor != 1.0 {
            id.push_str(&format!("_e{}", self.modulus_factor));
        }
        id
    }
}

/// The variants: L/D = 3 at 3 rad/s, then the shear-rate check at half the rate, then
/// L/D = 5 and 2 (Börzsönyi's θ falls with L/D), then at L/D = 5 (the fewest rods) a second
/// seed (the run-to-run spread) and E doubled and halved (the modulus check).
pub fn variants(quick: bool) -> Vec<Variant> {
    let base = Variant {
        aspect: 3.0,
        omega: 3.0,
        window_start: 0.8,
        duration: 1.8,
        seed: 1,
        modulus_factor: 1.0,
    };
    if quick {
        return vec![Variant {
            window_start: 0.15,
            duration: 0.25,
            ..base
        }];
    }
    vec![
        base,
        Variant { omega: 1.5, ..base },
        Variant {
            aspect: 5.0,
            ..base
        },
        Variant {
            aspect: 2.0,
            ..base
        },
        Variant {
            aspect: 5.0,
            seed: 2,
            ..base
        },
        Variant {
            aspect: 5.0,
            modulus_factor: 2.0,
            ..base
        },
        Variant {
            aspect: 5.0,
            modulus_factor: 0.5,
            ..base
        },
    ]
}

/// The scene of `v` from the shipped drum scene.
pub fn scene(base: &Value, v: &Variant) -> Result<Value, String> {
    let mut s = base.clone();
    let drum = &base["walls"][0]["drum"];
    let radius = drum["radius"].as_f64().ok_or("base: drum radius")?;
    let length = drum["length"].as_f64().ok_or("base: drum length")?;
    let rod_volume =
        std::f64::consts::PI * RADIUS * RADIUS * (v.aspect * DIAMETER + 4.0 / 3.0 * RADIUS);
    // 40% of the drum at a bulk fraction of 0.55; 30% for L/D > 3, whose random insertion
    // jams before 0.22 of the drum's volume
    let filled = if v.aspect > 3.0 { 0.3 } else { 0.4 };
    let fill = filled * 0.55 * std::f64::consts::PI * radius * radius * length;
    s["name"] = json!(format!("drum, L/D = {}, {} rad/s", v.aspect, v.omega));
    s["walls"][0]["motion"] = json!([{ "angular_velocity": [0, v.omega, 0] }]);
    let ins = &mut s["insert"][0];
    ins["count"] = json!((fill / rod_volume).round() as u64);
    ins["rods"]["length"] = json!(v.aspect * DIAMETER);
    // the shipped seed and modulus left as they are (the scene, and so the run, unchanged)
    if v.seed != 1 {
        ins["seed"] = json!(v.seed);
    }
    if v.modulus_factor != 1.0 {
        let scale = base["young_modulus_scale"].as_f64().unwrap_or(1.0);
        s["young_modulus_scale"] = json!(scale * v.modulus_factor);
    }
    s["measure"][0]["start"] = json!(v.window_start);
    s["duration"] = json!(v.duration);
    s["output"] = json!({ "sample_interval": 0.02, "contact_interval": v.duration, "vtk_interval": v.duration });
    set_step_fraction(&mut s, 0.1)?;
    Ok(s)
}

/// One trajectory row: time, position, axis, velocity.
struct Sample {
    time: f64,
    position: Vector,
    axis: Vector,
    velocity: Vector,
}

fn read_trajectory(path: &Path, from: f64) -> Result<Vec<Sample>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut out = Vec::new();
    for line in text.lines().skip(1) {
        let c: Vec<f64> = line
            .split(',')
            .map(|x| x.parse().unwrap_or(f64::NAN))
            .collect();
        if c.len() < 12 || c[0] < from {
            continue;
        }
        let (qx, qy, qz, qw) = (c[5], c[6], c[7], c[8]);
        // the body's z axis rotated by the quaternion
        let axis = Vector::new(
            2.0 * (qx * qz + qw * qy),
            2.0 * (qy * qz - qw * qx),
            1.0 - 2.0 * (qx * qx + qy * qy),
        );
        out.push(Sample {
            time: c[0],
            position: Vector::new(c[2], c[3], c[4]),
            axis,
            velocity: Vector::new(c[9], c[10], c[11]),
        });
    }
    Ok(out)
}

/// The flowing layer's order: (rods-frames counted, S2, θ in degrees, flow direction, frames).
struct LayerOrder {
    count: usize,
    frames: usize,
    s2: f64,
    theta_deg: f64,
    mean_rod_angle_deg: f64,
    flow: Vector,
    mean_speed: f64,
}

fn layer_order(samples: &[Sample], omega: f64, half_slab: f64) -> Option<LayerOrder> {
    let spin = Vector::new(0.0, omega, 0.0);
    let layer: Vec<&Sample> = samples
        .iter()
        .filter(|s| s.position.y.abs() < half_slab)
        .filter(|s| (s.velocity - spin.cross(s.position)).length() > LAYER_SPEED)
        .collect();
    if layer.len() < 10 {
        return None;
    }
    let mut v = Vector::ZERO;
    let mut q = Matrix3::<f64>::zeros();
    for s in &layer {
        v += Vector::new(s.velocity.x, 0.0, s.velocity.z);
        let u = Vector3::new(s.axis.x, s.axis.y, s.axis.z);
        q += u * u.transpose();
    }
    let n = layer.len() as f64;
    let flow = v.normalize();
    let q = (q / n) * 1.5 - Matrix3::identity() * 0.5;
    let eig = SymmetricEigen::new(q);
    let (imax, s2) = eig
        .eigenvalues
        .iter()
        .enumerate()
        .fold((0, f64::MIN), |a, (i, &e)| if e > a.1 { (i, e) } else { a });
    let d = eig.eigenvectors.column(imax);
    let director = Vector::new(d[0], d[1], d[2]);
    // the shear plane: flow and depth (normal to the flow in the xz plane)
    let depth = Vector::Y.cross(flow);
    let (a, b) = (director.dot(flow), director.dot(depth));
    let theta = b.atan2(a).to_degrees();
    let theta = if theta > 90.0 {
        theta - 180.0
    } else if theta < -90.0 {
        theta + 180.0
    } else {
        theta
    };
    let mean_rod_angle = layer
        .iter()
        .map(|s| s.axis.dot(flow).abs().min(1.0).acos().to_degrees())
        .sum::<f64>()
        / n;
    let mut times: Vec<f64> = layer.iter().map(|s| s.time).collect();
    times.dedup();
    Some(LayerOrder {
        count: layer.len(),
        frames: times.len(),
        s2,
        theta_deg: theta.abs(),
        mean_rod_angle_deg: mean_rod_angle,
        flow,
        mean_speed: layer.iter().map(|s| s.velocity.length()).sum::<f64>() / n,
    })
}

/// The flowing layer's S2 and θ frame by frame (time, rods, S2, θ), as CSV.
fn frame_series(samples: &[Sample], omega: f64, half_slab: f64) -> String {
    let mut t = String::from("time_s,layer_rods,s2,theta_deg,mean_rod_angle_deg\n");
    let mut start = 0;
    while start < samples.len() {
        let time = samples[start].time;
        let end = samples[start..]
            .iter()
            .position(|s| s.time != time)
            .map_or(samples.len(), |k| start + k);
        if let Some(o) = layer_order(&samples[start..end], omega, half_slab) {
            let _ = writeln!(
                t,
                "{time},{},{},{},{}",
                o.count, o.s2, o.theta_deg, o.mean_rod_angle_deg
            );
        }
        start = end;
    }
    t
}

/// Runs the drum variants; writes `results.csv`.
pub fn run(root: &Path, work: &Path, results: &Path, quick: bool) -> Result<(), String> {
    let p = root.join("scenes/bulk_drum.json");
    let base: Value = serde_json::from_str(
        &std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?,
    )
    .map_err(|e| e.to_string())?;
    let length = base["walls"][0]["drum"]["length"]
        .as_f64()
        .ok_or("base: drum length")?;
    let mut t = String::from("aspect,omega_rad_s,rods,window_start_s,window_end_s,layer_rod_frames,frames,layer_speed_m_s,flow_x,flow_z,s2,theta_deg,mean_rod_angle_deg,bulk_s2_azimuthal,bulk_mean_angle_azimuthal_deg,time_step,wall_s,seed,young_modulus_factor\n");
    for v in variants(quick) {
        let s = scene(&base, &v)?;
        let rods = s["insert"][0]["count"].as_u64().unwrap_or(0);
        let Some(out) = run_variant(&work.join(v.id()), &s)? else {
            continue;
        };
        let samples = read_trajectory(&out.run_dir.join("trajectory.csv"), 0.0)?;
        let rod_length = (v.aspect + 1.0) * DIAMETER;
        let half_slab = 0.5 * length - rod_length;
        // the series over the whole run, the order over the window (samples are in time order)
        write(
            &results.join(format!("series_{}.csv", v.id())),
            &frame_series(&samples, v.omega, half_slab),
        );
        let first = samples.partition_point(|s| s.time < v.window_start - 1e-9);
        let order = layer_order(&samples[first..], v.omega, half_slab).ok_or("no flowing layer")?;
        let bulk = second_half(&out.bulk, "bulk").cloned().unwrap_or_default();
        let _ = writeln!(
            t,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{:e},{:.1},{},{}",
            v.aspect,
            v.omega,
            rods,
            v.window_start,
            v.duration,
            order.count,
            order.frames,
            order.mean_speed,
            order.flow.x,
            order.flow.z,
            order.s2,
            order.theta_deg,
            order.mean_rod_angle_deg,
            bulk["s2"],
            bulk["mean_angle_deg"],
            out.summary["time_step"].as_f64().unwrap_or(f64::NAN),
            out.wall_s,
            v.seed,
            v.modulus_factor
        );
        eprintln!(
            "shear {}: layer {} rod-frames, S2 {:.3}, theta {:.1} deg, mean rod angle {:.1} deg, flow ({:.2}, {:.2}), wall {:.0} s",
            v.id(), order.count, order.s2, order.theta_deg, order.mean_rod_angle_deg, order.flow.x, order.flow.z, out.wall_s
        );
        write(&results.join("results.csv"), &t);
    }
    Ok(())
}
