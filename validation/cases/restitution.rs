//! Case 3: head-on impacts of the six patterns on real rapier bodies without gravity or
//! friction: rebound ratio against e, and (undamped) peak force, peak overlap and contact
//! duration against Hertz or linear-oscillator theory with each pattern's k (typed from the
//! paper) and the effective mass, along a line through both centres of mass; then
//! off-centre impacts (a rod landing on one cap, a T near a rod's end, rods crossing away
//! from their centres), whose contact point rebounds at e when the dashpots use the
//! effective mass at the contact point (rotation included).

use super::theory::{self, ABS, BRASS};
use super::{num, series, CaseReport, Check, Ctx, ImpactTrace, Row};
use rapier_rods::prelude::*;

/// The six patterns, as set up here.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Setup {
    /// A brass rod standing on end falls onto the ABS wall (axis along the normal).
    CapWall,
    /// A brass rod lying flat falls onto the ABS wall.
    CylinderWall,
    /// Two brass rods end to end along their common axis.
    CapCap,
    /// A T: a vertical rod's cap comes down on the middle of a horizontal rod.
    CapCylinder,
    /// Two brass rods side by side, approaching across their axes.
    Parallel,
    /// Two brass rods crossing at 60°, approaching along their common normal.
    Inclined,
}

impl Setup {
    /// All six, in the paper's order.
    pub const ALL: [Setup; 6] = [
        Setup::CylinderWall,
        Setup::CapWall,
        Setup::CapCap,
        Setup::CapCylinder,
        Setup::Parallel,
        Setup::Inclined,
    ];

    /// The pattern the crate should report.
    pub fn pattern(self) -> ContactPattern {
        match self {
            Setup::CapWall => ContactPattern::CapWall,
            Setup::CylinderWall => ContactPattern::CylinderWall,
            Setup::CapCap => ContactPattern::CapCap,
            Setup::CapCylinder => ContactPattern::CapCylinder,
            Setup::Parallel => ContactPattern::ParallelCylinders,
            Setup::Inclined => ContactPattern::InclinedCylinders,
        }
    }

    /// Whether the law is Hertz (eq 8) rather than linear (eq 5).
    pub fn hertz(self) -> bool {
        !matches!(self, Setup::CylinderWall | Setup::Parallel)
    }

    /// The stiffness by hand: N/m^1.5 (Hertz) or N/m (line), and its source.
    pub fn k(self) -> (f64, &'static str) {
        let (r, l) = (theory::R, theory::L);
        match self {
            Setup::CapWall => (theory::eq9_k(r, BRASS, ABS), "eq 9"),
            Setup::CylinderWall => (
                theory::eq4_k(
                    l,
                    r,
                    theory::compliance(BRASS) + theory::compliance(ABS),
                    theory::MAX_LINE_LOAD,
                )
                .0,
                "eq 4 fitted",
            ),
            Setup::CapCap => (theory::eq10_k(r, BRASS), "eq 10"),
            Setup::CapCylinder => (theory::eq11_k(r, BRASS), "eq 11"),
            Setup::Parallel => (
                theory::eq13_k(l, r, BRASS, theory::MAX_LINE_LOAD).0,
                "eq 13 fitted",
            ),
            Setup::Inclined => (theory::eq14_k(r, BRASS, 60f64.to_radians()), "eq 14 at 60°"),
        }
    }

    /// Effective mass (kg): the rod's own against a wall, half of it for two equal rods.
    pub fn effective_mass(self) -> f64 {
        let m = theory::rod_mass(theory::R, theory::L, BRASS.rho);
        match self {
            Setup::CapWall | Setup::CylinderWall => m,
            _ => 0.5 * m,
        }
    }
}

/// A built impact scene: the moving rod A, the other body B (rod or wall), the unit vector
/// from A towards B along which they approach, and the centre distance at first touch.
pub struct Impact {
    /// The world.
    pub world: RodWorld,
    /// The moving rod.
    pub a: RodHandle,
    /// The other rod, if not a wall.
    pub b: Option<RodHandle>,
    /// From A towards B (the approach direction).
    pub n: Vector,
    /// Centre-to-centre (or centre-to-wall) distance along `n` at which the bodies touch.
    pub touch: f64,
}

impl Impact {
    /// Builds the scene for `setup` at approach speed `v` (m/s) with restitution `e` and
    /// friction `mu` (all pairs), a gap of 1 µm, no gravity, the automatic step for speed v.
    pub fn new(setup: Setup, v: f64, e: f64, mu: f64) -> Impact {
        let mut materials = MaterialSet::paper();
        materials
            .set_default_pair(PairProperties::new(mu, e))
            .expect("valid pair");
        let brass = materials.id("brass").unwrap();
        let abs = materials.id("abs").unwrap();
        let mut world = RodWorld::new(materials);
        world.set_gravity(Vector::ZERO).unwrap();
        let (r, l, gap) = (theory::R, theory::L, 1e-6);
        let rod = |axis: Vector, at: Vector, vel: Vector| {
            RodBuilder::new(r, l, brass)
                .axis(axis)
                .translation(at)
                .linvel(vel)
        };
        let z = Vector::Z;
        let (a, b, n, touch) = match setup {
            Setup::CapWall | Setup::CylinderWall => {
                world
                    .insert_wall(WallBuilder::plane(Vector::ZERO, z, abs))
                    .unwrap();
                let (axis, h) = if setup == Setup::CapWall {
                    (z, 0.5 * l + r)
                } else {
                    (Vector::X, r)
                };
                let a = world.insert_rod(rod(axis, z * (h + gap), -z * v)).unwrap();
                (a, None, -z, h)
            }
            Setup::CapCap => {
                let a = world
                    .insert_rod(rod(Vector::X, Vector::ZERO, Vector::X * v))
                    .unwrap();
                let b = world
                    .insert_rod(rod(
                        Vector::X,
                        Vector::X * (l + 2.0 * r + gap),
                        Vector::ZERO,
                    ))
                    .unwrap();
                (a, Some(b), Vector::X, l + 2.0 * r)
            }
            Setup::CapCylinder => {
                let h = 0.5 * l + 2.0 * r;
                let a = world.insert_rod(rod(z, z * (h + gap), -z * v)).unwrap();
                let b = world
                    .insert_rod(rod(Vector::X, Vector::ZERO, Vector::ZERO))
                    .unwrap();
                (a, Some(b), -z, h)
            }
            Setup::Parallel => {
                let a = world
                    .insert_rod(rod(Vector::X, Vector::ZERO, Vector::Y * v))
                    .unwrap();
                let b = world
                    .insert_rod(rod(Vector::X, Vector::Y * (2.0 * r + gap), Vector::ZERO))
                    .unwrap();
                (a, Some(b), Vector::Y, 2.0 * r)
            }
            Setup::Inclined => {
                let t = 60f64.to_radians();
                let a = world
                    .insert_rod(rod(
                        Vector::new(t.cos(), t.sin(), 0.0),
                        z * (2.0 * r + gap),
                        -z * v,
                    ))
                    .unwrap();
                let b = world
                    .insert_rod(rod(Vector::X, Vector::ZERO, Vector::ZERO))
                    .unwrap();
                (a, Some(b), -z, 2.0 * r)
            }
        };
        world.set_impact_speed(v).unwrap();
        world.use_auto_time_step().unwrap();
        Impact {
            world,
            a,
            b,
            n,
            touch,
        }
    }

    fn pos(&self, h: Option<RodHandle>) -> Vector {
        h.map_or(Vector::ZERO, |h| self.world.rod_body(h).translation())
    }

    fn vel(&self, h: Option<RodHandle>) -> Vector {
        h.map_or(Vector::ZERO, |h| self.world.rod_body(h).linvel())
    }

    /// The overlap along the line of centres (m), negative when apart.
    pub fn overlap(&self) -> f64 {
        self.touch - (self.pos(self.b) - self.pos(Some(self.a))).dot(self.n)
    }

    /// The approach speed along the line of centres (m/s), positive when closing.
    pub fn approach(&self) -> f64 {
        (self.vel(Some(self.a)) - self.vel(self.b)).dot(self.n)
    }
}

/// What one impact gave.
pub struct Outcome {
    /// Rebound ratio: separation speed after / approach speed before.
    pub ratio: f64,
    /// Contact duration (s) from the zero crossings of the overlap.
    pub duration: f64,
    /// Peak overlap (m), parabola through the largest samples.
    pub peak_overlap: f64,
    /// Peak normal force (N) from the contact records, parabola through the largest samples.
    pub peak_force: f64,
    /// (t, F) samples of the normal force (s, N), from before the contact to after it.
    pub force: Vec<(f64, f64)>,
    /// Steps whose contact had another pattern than the intended one.
    pub wrong_pattern: usize,
    /// The law's constant seen in the contact records at the largest force: F/δ^1.5 (Hertz)
    /// or F/δ (line), with the record's own overlap.
    pub k_seen: f64,
    /// The overlap (m) at which `k_seen` was read.
    pub overlap_seen: f64,
    /// The line part's own constant in the same record: its force over the overlap, F_line/δ
    /// (N/m), NaN for a point contact.
    pub line_k_seen: f64,
    /// Steps in contact.
    pub contact_steps: usize,
    /// The time step (s).
    pub dt: f64,
}

/// Runs one impact to the end of the contact.
pub fn impact(setup: Setup, v: f64, e: f64) -> Outcome {
    let mut s = Impact::new(setup, v, e, 0.0);
    let dt = s.world.time_step();
    let v0 = s.approach();
    let mut trace = ImpactTrace::new(dt, s.world.time(), s.overlap());
    let (mut wrong, mut steps) = (0, 0);
    let (mut f_best, mut k_seen, mut overlap_seen) = (0.0f64, f64::NAN, f64::NAN);
    let mut line_k_seen = f64::NAN;
    for _ in 0..5_000_000 {
        s.world.step();
        let t = s.world.time();
        let d = s.overlap();
        let f: f64 = s
            .world
            .contacts()
            .iter()
            .map(|c| c.forces.normal_force)
            .sum();
        if let Some(c) = s.world.contacts().first() {
            if c.forces.normal_force > f_best {
                f_best = c.forces.normal_force;
                let p = if setup.hertz() { 1.5 } else { 1.0 };
                k_seen = f_best / c.forces.overlap.powf(p);
                overlap_seen = c.forces.overlap;
                line_k_seen = if c.forces.contact_length > 0.0 {
                    c.forces.line_force / c.forces.overlap
                } else {
                    f64::NAN
                };
            }
        }
        if !s.world.contacts().is_empty() {
            steps += 1;
            wrong += s
                .world
                .contacts()
                .iter()
                .filter(|c| c.pattern() != setup.pattern())
                .count();
        }
        if trace.record(t, d, f, s.world.contacts().is_empty()) {
            break;
        }
    }
    // a few samples after the end, for the plot
    for _ in 0..5 {
        s.world.step();
        trace.record_after(s.world.time());
    }
    Outcome {
        ratio: -s.approach() / v0,
        duration: trace.duration(),
        peak_overlap: trace.peak_overlap(),
        peak_force: trace.peak_force(),
        force: trace.samples,
        wrong_pattern: wrong,
        k_seen,
        overlap_seen,
        line_k_seen,
        contact_steps: steps,
        dt,
    }
}

/// Runs the case.
pub fn run(ctx: &Ctx) -> CaseReport {
    let mut rep = CaseReport::new(
        "restitution",
        "Head-on impacts of the six patterns: rebound against e; peak force, overlap, duration against theory",
    );
    let speeds: &[f64] = if ctx.fast { &[0.5] } else { &[0.1, 0.5, 2.0] };
    let es: &[f64] = if ctx.fast {
        &[0.6, 1.0]
    } else {
        &[0.3, 0.6, 0.9, 1.0]
    };
    let mut ratio_table =
        String::from("Rebound ratios (separation / approach speed):\n\n| pattern |");
    for &v in speeds {
        for &e in es {
            ratio_table.push_str(&format!(" {v} m/s, e={e} |"));
        }
    }
    ratio_table.push_str("\n|---|");
    for _ in 0..speeds.len() * es.len() {
        ratio_table.push_str("---:|");
    }
    ratio_table.push('\n');
    let mut step_table = String::from(
        "Steps per contact (undamped, automatic step for the impact speed):\n\n| pattern |",
    );
    for &v in speeds {
        step_table.push_str(&format!(" {v} m/s |"));
    }
    step_table.push_str("\n|---|");
    for _ in speeds {
        step_table.push_str("---:|");
    }
    step_table.push('\n');
    for setup in Setup::ALL {
        let name = setup.pattern().name();
        let (k, ksrc) = setup.k();
        let m = setup.effective_mass();
        let mut wrong = 0;
        let mut steps_total = 0;
        ratio_table.push_str(&format!("| {name} |"));
        step_table.push_str(&format!("| {name} |"));
        let mut plot_e06 = None;
        let mut plot_e1 = None;
        for &v in speeds {
            for &e in es {
                let o = impact(setup, v, e);
                wrong += o.wrong_pattern;
                steps_total += o.contact_steps;
                ratio_table.push_str(&format!(" {} |", num(o.ratio)));
                rep.push(
                    Row::new(
                        format!("{name}, v = {v} m/s, e = {e}: rebound ratio"),
                        o.ratio,
                        e,
                        Check::Rel(0.01),
                    )
                    .src("input e"),
                );
                if v == 0.5 && e == 0.6 {
                    plot_e06 = Some(o.force.clone());
                }
                if e == 1.0 && v == speeds[0] {
                    // Lying flat, the rod's two ends add their own eq 9 contacts at the same
                    // depth (the model's wall contact, src/contact/geometry.rs).
                    if !setup.hertz() {
                        // the line part alone: eq 5 with eq 4's (eq 13's) constant, without
                        // the ends the wall contact adds
                        rep.push(
                            Row::new(
                                format!(
                                    "{name}: the line part's own constant in the contact records, F_line/δ at peak (N/m)"
                                ),
                                o.line_k_seen,
                                k,
                                Check::Rel(1e-6),
                            )
                            .src(format!("{ksrc}, typed from the paper")),
                        );
                    }
                    let (k, ksrc) = if setup == Setup::CylinderWall {
                        let k9 = theory::eq9_k(theory::R, BRASS, ABS);
                        (
                            k + 2.0 * k9 * o.overlap_seen.sqrt(),
                            format!("{ksrc} + 2 × eq 9 at the ends"),
                        )
                    } else {
                        (k, ksrc.to_string())
                    };
                    rep.push(
                        Row::new(
                            format!(
                                "{name}: law constant in the contact records, F/δ^{} at peak ({})",
                                if setup.hertz() { "1.5" } else { "1" },
                                if setup.hertz() { "N/m^1.5" } else { "N/m" }
                            ),
                            o.k_seen,
                            k,
                            Check::Rel(1e-6),
                        )
                        .src(format!("{ksrc}, typed from the paper")),
                    );
                }
                if e == 1.0 {
                    let (tc, dmax, fmax) = if setup.hertz() {
                        theory::hertz_impact(m, k, v)
                    } else {
                        theory::linear_impact(m, k, v)
                    };
                    let src = if setup.hertz() {
                        format!("Hertz impact, {ksrc}, m* = {}", num(m))
                    } else {
                        format!("linear oscillator, {ksrc}, m* = {}", num(m))
                    };
                    rep.push(
                        Row::new(
                            format!("{name}, v = {v} m/s, e = 1: contact duration (s)"),
                            o.duration,
                            tc,
                            Check::Rel(0.02),
                        )
                        .src(src.clone()),
                    );
                    rep.push(
                        Row::new(
                            format!("{name}, v = {v} m/s, e = 1: peak overlap (m)"),
                            o.peak_overlap,
                            dmax,
                            Check::Rel(0.02),
                        )
                        .src(src.clone()),
                    );
                    rep.push(
                        Row::new(
                            format!("{name}, v = {v} m/s, e = 1: peak force (N)"),
                            o.peak_force,
                            fmax,
                            Check::Rel(0.02),
                        )
                        .src(src),
                    );
                    step_table.push_str(&format!(" {:.0} |", o.duration / o.dt));
                    if v == 0.5 {
                        plot_e1 = Some(o.force.clone());
                    }
                }
            }
        }
        ratio_table.push('\n');
        step_table.push('\n');
        rep.push(
            Row::new(
                format!("{name}: contact steps in another pattern (of {steps_total})"),
                wrong as f64,
                0.0,
                Check::AtMost,
            )
            .src("set-up"),
        );
        if ctx.out.is_some() {
            let us = |pts: Vec<(f64, f64)>| -> Vec<(f64, f64)> {
                pts.into_iter().map(|(t, f)| (t * 1e6, f)).collect()
            };
            let mut s = Vec::new();
            if let Some(p) = plot_e06 {
                s.push(series("model, e = 0.6", 0, false, us(p)));
            }
            if let Some(p) = plot_e1 {
                s.push(series("model, e = 1", 1, false, us(p)));
            }
            // theory, undamped, starting at the measured onset (the gap is closed at t = 1 µm / v)
            let onset = 1e-6 / 0.5;
            let th = if setup.hertz() {
                theory::hertz_force_curve(m, k, 0.5)
            } else {
                theory::linear_force_curve(m, k, 0.5)
            };
            let th: Vec<(f64, f64)> = th
                .into_iter()
                .map(|(t, f)| ((t + onset) * 1e6, f))
                .collect();
            s.push(series(
                if setup.hertz() {
                    "Hertz theory, undamped"
                } else {
                    "linear oscillator, undamped"
                },
                3,
                true,
                th,
            ));
            rep.plot(
                ctx,
                &format!("restitution_{name}.png"),
                &format!(
                    "{name}: normal force against time of a head-on impact at 0.5 m/s, e = 0.6 \
                     and e = 1 (brass rods, ABS wall), and the undamped theory."
                ),
                (
                    &format!("{name}: head-on impact at 0.5 m/s"),
                    "time t (µs)",
                    "normal force F (N)",
                ),
                &s,
            );
        }
    }
    rep.notes.push(ratio_table);
    rep.notes.push(step_table);
    off_centre(&mut rep, ctx);
    rep
}

/// An off-centre impact: which bodies and where they meet.
#[derive(Clone, Copy, Debug)]
enum OffCentre {
    /// A brass rod tilted by the angle (rad) from the ABS floor lands on its lower cap.
    CapLanding(f64),
    /// A vertical rod's cap comes down on a free horizontal rod at this fraction of its half
    /// length from its centre (a T near the end).
    TNearEnd(f64),
    /// Two free rods crossing at 90°, meeting at these fractions of their half lengths from
    /// their centres.
    Crossed(f64, f64),
}

/// The normal velocity of the contact point (relative, along the first contact's normal)
/// after the impact over the one before: Newton's rule says e.
fn off_centre_rebound(kind: OffCentre, e: f64) -> f64 {
    let mut materials = MaterialSet::paper();
    materials
        .set_default_pair(PairProperties::new(0.0, e))
        .unwrap();
    let (brass, abs) = (materials.id("brass").unwrap(), materials.id("abs").unwrap());
    let mut w = RodWorld::new(materials);
    w.set_gravity(Vector::ZERO).unwrap();
    let (r, h) = (theory::R, 0.5 * theory::L);
    let v = 0.5;
    let gap = 1e-6;
    let rod = |axis: Vector, at: Vector, vel: Vector| {
        RodBuilder::new(r, theory::L, brass)
            .axis(axis)
            .translation(at)
            .linvel(vel)
    };
    let (a, b) = match kind {
        OffCentre::CapLanding(tilt) => {
            w.insert_wall(WallBuilder::plane(Vector::ZERO, Vector::Z, abs))
                .unwrap();
            let axis = Vector::new(tilt.cos(), 0.0, tilt.sin());
            let c = Vector::new(0.0, 0.0, h * tilt.sin() + r + gap);
            (
                w.insert_rod(rod(axis, c, Vector::new(0.0, 0.0, -v)))
                    .unwrap(),
                None,
            )
        }
        OffCentre::TNearEnd(f) => {
            let lower = w
                .insert_rod(rod(Vector::X, Vector::ZERO, Vector::ZERO))
                .unwrap();
            let c = Vector::new(f * h, 0.0, h + 2.0 * r + gap);
            let upper = w
                .insert_rod(rod(Vector::Z, c, Vector::new(0.0, 0.0, -v)))
                .unwrap();
            (upper, Some(lower))
        }
        OffCentre::Crossed(fa, fb) => {
            let lower = w
                .insert_rod(rod(Vector::X, Vector::ZERO, Vector::ZERO))
                .unwrap();
            let c = Vector::new(fa * h, -fb * h, 2.0 * r + gap);
            let upper = w
                .insert_rod(rod(Vector::Y, c, Vector::new(0.0, 0.0, -v)))
                .unwrap();
            (upper, Some(lower))
        }
    };
    w.set_impact_speed(v).unwrap();
    w.use_auto_time_step().unwrap();
    // the material points of the first contact, in each body's frame, and its normal
    let mut first: Option<(Vector, Option<Vector>, Vector)> = None;
    let normal_speed = |w: &RodWorld, pa: Vector, pb: Option<Vector>, n: Vector| {
        let va = {
            let rb = w.rod_body(a);
            let p = rb.position().transform_point(pa);
            rb.linvel() + rb.angvel().cross(p - rb.translation())
        };
        let vb = match (b, pb) {
            (Some(b), Some(pb)) => {
                let rb = w.rod_body(b);
                let p = rb.position().transform_point(pb);
                rb.linvel() + rb.angvel().cross(p - rb.translation())
            }
            _ => Vector::ZERO,
        };
        (va - vb).dot(n)
    };
    let mut before = 0.0;
    for _ in 0..5_000_000 {
        w.step();
        match (first, w.contacts().first()) {
            (None, Some(c)) => {
                let p = c.forces.point;
                let pa = w.rod_body(a).position().inverse().transform_point(p);
                let pb = b.map(|b| w.rod_body(b).position().inverse().transform_point(p));
                first = Some((pa, pb, c.forces.normal));
                // the approach before the contact, extrapolated back from the initial state
                before = -v * c.forces.normal.z;
            }
            (Some((pa, pb, n)), None) => return normal_speed(&w, pa, pb, n) / -before,
            _ => {}
        }
    }
    f64::NAN
}

/// Off-centre impacts: the rebound at the contact point against e.
fn off_centre(rep: &mut CaseReport, ctx: &Ctx) {
    let kinds: Vec<(String, OffCentre)> = {
        let tilts: &[f64] = if ctx.fast {
            &[10.0, 60.0]
        } else {
            &[5.0, 10.0, 30.0, 60.0]
        };
        let mut k: Vec<(String, OffCentre)> = tilts
            .iter()
            .map(|&d| {
                (
                    format!("cap landing, rod tilted {d}°"),
                    OffCentre::CapLanding(d.to_radians()),
                )
            })
            .collect();
        k.push((
            "T near the end (cap at 0.8 h from the centre)".into(),
            OffCentre::TNearEnd(0.8),
        ));
        k.push((
            "crossed at 90°, 0.7 h and 0.4 h from the centres".into(),
            OffCentre::Crossed(0.7, 0.4),
        ));
        k
    };
    let es: &[f64] = if ctx.fast { &[0.6] } else { &[0.3, 0.6, 0.9] };
    for (name, kind) in &kinds {
        for &e in es {
            rep.push(
                Row::new(
                    format!("off-centre, {name}, e = {e}: contact-point rebound ratio"),
                    off_centre_rebound(*kind, e),
                    e,
                    Check::Rel(0.02),
                )
                .src("Newton's rule at the contact point (input e)"),
            );
        }
    }
}
