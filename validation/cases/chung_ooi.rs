//! Case 4: the particle-impact benchmarks of Chung & Ooi (2011, Granular Matter 13:643-656),
//! tests 1-8, run on rods of cylinder length 0 (spheres: only cap patterns occur), and then on
//! a rod of length L > 0 hitting a wall end-on on its cap.
//!
//! Normal impacts (tests 1-3) are compared with Hertz theory and with the input e; oblique and
//! spinning impacts (tests 4-8) with the rigid-body impulse solution with Coulomb friction
//! ([`theory::oblique_impact`]): the paper's eq 7 has no tangential spring, so there is no
//! tangential compliance and no velocity reversal at small incidence, unlike the Maw, Barber
//! & Fawcett curves the benchmark paper shows.

use super::theory::{self, contact_velocity_1, ImpactBody, Mat, Planar};
use super::{num, series, CaseReport, Check, Ctx, ImpactTrace, Row};
use rapier_rods::app::output::Series;
use rapier_rods::contact::TangentialModel;
use rapier_rods::prelude::*;

/// Points of a plotted line.
type Pts = Vec<(f64, f64)>;

/// Aluminium oxide (alumina), as in Chung & Ooi's tests 1, 3, 4.
pub const ALUMINA: Mat = Mat {
    e: 380e9,
    nu: 0.23,
    rho: 4000.0,
};
/// Cast iron, tests 1 and 3.
pub const CAST_IRON: Mat = Mat {
    e: 100e9,
    nu: 0.25,
    rho: 7000.0,
};
/// Aluminium alloy, test 2 (ν: 0.33 as recalled; one third-party implementation uses 0.30).
pub const AL_ALLOY: Mat = Mat {
    e: 70e9,
    nu: 0.33,
    rho: 2700.0,
};
/// Magnesium alloy, test 2.
pub const MG_ALLOY: Mat = Mat {
    e: 40e9,
    nu: 0.35,
    rho: 1800.0,
};

/// A body of an impact: radius, cylinder length (0: sphere; the axis is along z, the
/// contact normal), velocity and spin.
#[derive(Clone, Copy, Debug)]
pub struct Ball {
    /// Radius (m).
    pub r: f64,
    /// Cylinder length (m); 0 for a sphere.
    pub len: f64,
    /// Velocity (m/s).
    pub v: Vector,
    /// Spin (rad/s).
    pub w: Vector,
}

impl Ball {
    /// A sphere of radius `r` (m) with velocity `v` and spin `w`.
    pub fn sphere(r: f64, v: Vector, w: Vector) -> Self {
        Ball { r, len: 0.0, v, w }
    }

    /// Mass (kg) and (I_x, I_z) of this body in material `m`.
    fn mass(&self, m: Mat) -> f64 {
        theory::rod_mass(self.r, self.len, m.rho)
    }

    /// The body for the rigid-body solution (spin about y, transverse moment).
    pub fn impact_body(&self, m: Mat) -> ImpactBody {
        ImpactBody {
            mass: self.mass(m),
            inertia: theory::rod_inertia(self.r, self.len, m.rho).0,
            arm: 0.5 * self.len + self.r,
        }
    }

    pub fn planar(&self) -> Planar {
        Planar {
            vt: self.v.x,
            vn: self.v.z,
            w: self.w.y,
        }
    }
}

/// An impact: body 1 above (falling along -z) onto a wall at z = 0 (material `m`) or onto
/// body 2 below it (z < 0); one material for everything.
pub struct Spec {
    /// Material.
    pub m: Mat,
    /// Upper body.
    pub b1: Ball,
    /// Lower body, or `None` for the wall.
    pub b2: Option<Ball>,
    /// Restitution.
    pub e: f64,
    /// Friction.
    pub mu: f64,
    /// The step as a fraction of the automatic one.
    pub step_factor: f64,
    /// The tangential law.
    pub tangential: TangentialModel,
    /// The wall's material, if not `m`.
    pub wall: Option<Mat>,
}

/// What an impact gave.
pub struct Outcome {
    /// Final (velocity, spin) of body 1 and of body 2 (zero for the wall).
    pub after: [(Vector, Vector); 2],
    /// Contact duration (s), from the zero crossings of the overlap.
    pub duration: f64,
    /// Peak overlap (m).
    pub peak_overlap: f64,
    /// Peak normal force (N).
    pub peak_force: f64,
    /// (t, F) samples (s, N).
    pub force: Vec<(f64, f64)>,
    /// Contact steps in another pattern than cap on wall / cap on cap.
    pub wrong_pattern: usize,
}

/// Runs an impact with a 1 µm gap, no gravity, the automatic step for the approach speed.
pub fn collide(spec: &Spec) -> Outcome {
    let mut materials = MaterialSet::new();
    let id = materials
        .insert(
            "solid",
            Material::new(spec.m.e, spec.m.nu, spec.m.rho).expect("valid material"),
        )
        .unwrap();
    let wall_id = match spec.wall {
        Some(w) => materials
            .insert(
                "wall",
                Material::new(w.e, w.nu, w.rho).expect("valid material"),
            )
            .unwrap(),
        None => id,
    };
    materials
        .set_default_pair(PairProperties {
            tangential: spec.tangential,
            ..PairProperties::new(spec.mu, spec.e)
        })
        .unwrap();
    let mut world = RodWorld::new(materials);
    world.set_gravity(Vector::ZERO).unwrap();
    let gap = 1e-6;
    let half = |b: &Ball| 0.5 * b.len + b.r;
    let builder = |b: &Ball, z: f64| {
        RodBuilder::new(b.r, b.len, id)
            .axis(Vector::Z)
            .translation(Vector::new(0.0, 0.0, z))
            .linvel(b.v)
            .angvel(b.w)
    };
    let h1 = world
        .insert_rod(builder(&spec.b1, half(&spec.b1) + gap))
        .unwrap();
    let h2 = match spec.b2 {
        Some(b2) => Some(world.insert_rod(builder(&b2, -half(&b2))).unwrap()),
        None => {
            world
                .insert_wall(WallBuilder::plane(Vector::ZERO, Vector::Z, wall_id))
                .unwrap();
            None
        }
    };
    let touch = half(&spec.b1) + spec.b2.as_ref().map_or(0.0, half);
    let approach = -spec.b1.v.z + spec.b2.map_or(0.0, |b| b.v.z);
    world.set_impact_speed(approach).unwrap();
    let dt = world.use_auto_time_step().unwrap() * spec.step_factor;
    world.set_time_step(dt).unwrap();
    let overlap = |w: &RodWorld| {
        let z1 = w.rod_body(h1).translation().z;
        let z2 = h2.map_or(0.0, |h| w.rod_body(h).translation().z);
        touch - (z1 - z2)
    };
    let intended = if h2.is_some() {
        ContactPattern::CapCap
    } else {
        ContactPattern::CapWall
    };
    let mut trace = ImpactTrace::new(dt, 0.0, overlap(&world));
    let mut wrong = 0;
    for _ in 0..5_000_000 {
        world.step();
        let (t, d) = (world.time(), overlap(&world));
        let f: f64 = world.contacts().iter().map(|c| c.forces.normal_force).sum();
        wrong += world
            .contacts()
            .iter()
            .filter(|c| c.pattern() != intended)
            .count();
        if trace.record(t, d, f, world.contacts().is_empty()) {
            break;
        }
    }
    for _ in 0..3 {
        world.step();
        trace.record_after(world.time());
    }
    let state = |h: Option<RodHandle>| {
        h.map_or((Vector::ZERO, Vector::ZERO), |h| {
            let rb = world.rod_body(h);
            (rb.linvel(), rb.angvel())
        })
    };
    Outcome {
        after: [state(Some(h1)), state(h2)],
        duration: trace.duration(),
        peak_overlap: trace.peak_overlap(),
        peak_force: trace.peak_force(),
        force: trace.samples,
        wrong_pattern: wrong,
    }
}

/// Hertz constant (N/m^1.5) of two bodies of material `m` with radii `r1`, `r2` (wall: ∞):
/// `(4/3) E* sqrt(R*)`, `E* = E/(2(1-ν²))` (Johnson eq 4.22; eqs 9 and 10 for one material).
fn hertz_k(m: Mat, r1: f64, r2: f64) -> f64 {
    let es = m.e / (2.0 * (1.0 - m.nu * m.nu));
    let rs = if r2.is_finite() {
        r1 * r2 / (r1 + r2)
    } else {
        r1
    };
    4.0 / 3.0 * es * rs.sqrt()
}

/// The measured force-time curve of an impact and Hertz's (effective mass `m_star`, constant
/// `k`, approach speed `v`), in µs and kN; the Hertz curve starts where the gap `gap` (m) has
/// closed at speed `v`.
fn force_series(
    name: &str,
    i: usize,
    o: &Outcome,
    m_star: f64,
    k: f64,
    v: f64,
    gap: f64,
) -> [Series; 2] {
    let onset = gap / v;
    [
        series(
            &format!("{name}, model"),
            i,
            false,
            o.force.iter().map(|&(t, f)| (t * 1e6, f * 1e-3)).collect(),
        ),
        series(
            &format!("{name}, Hertz"),
            i + 2,
            true,
            theory::hertz_force_curve(m_star, k, v)
                .into_iter()
                .map(|(t, f)| ((t + onset) * 1e6, f * 1e-3))
                .collect(),
        ),
    ]
}

/// Rows of a normal elastic impact against Hertz theory.
fn hertz_rows(rep: &mut CaseReport, label: &str, spec: &Spec, o: &Outcome) {
    let m1 = spec.b1.mass(spec.m);
    let (m_star, r2, v) = match spec.b2 {
        Some(b2) => {
            let m2 = b2.mass(spec.m);
            (m1 * m2 / (m1 + m2), b2.r, b2.v.z - spec.b1.v.z)
        }
        None => (m1, f64::INFINITY, -spec.b1.v.z),
    };
    let k = hertz_k(spec.m, spec.b1.r, r2);
    let (tc, dmax, fmax) = theory::hertz_impact(m_star, k, v);
    let src = format!(
        "Hertz: k = {} N/m^1.5, m* = {} kg, v = {v} m/s",
        num(k),
        num(m_star)
    );
    for (q, meas, exp) in [
        ("contact duration (s)", o.duration, tc),
        ("peak overlap (m)", o.peak_overlap, dmax),
        ("peak force (N)", o.peak_force, fmax),
    ] {
        rep.push(Row::new(format!("{label}: {q}"), meas, exp, Check::Rel(0.02)).src(src.clone()));
    }
}

pub fn planar_of(v: Vector, w: Vector) -> Planar {
    Planar {
        vt: v.x,
        vn: v.z,
        w: w.y,
    }
}

/// Oblique impact of body 1 on the wall, both measured and by rigid-body theory:
/// (measured after, expected after).
pub fn oblique_wall(m: Mat, b: Ball, e: f64, mu: f64) -> (Planar, Planar) {
    let o = collide(&Spec {
        m,
        b1: b,
        b2: None,
        e,
        mu,
        step_factor: 1.0,
        tangential: TangentialModel::Coulomb,
        wall: None,
    });
    let (exp, _) = theory::oblique_impact(
        b.impact_body(m),
        b.planar(),
        ImpactBody::WALL,
        Planar {
            vt: 0.0,
            vn: 0.0,
            w: 0.0,
        },
        e,
        mu,
    );
    (planar_of(o.after[0].0, o.after[0].1), exp)
}

/// Oblique impact of two alumina spheres, measured and by rigid-body theory:
/// (measured after for each, expected after for each, contact steps in a wrong pattern).
fn oblique_pair(
    b1: Ball,
    b2: Ball,
    e: f64,
    mu: f64,
) -> ((Planar, Planar), (Planar, Planar), usize) {
    let o = collide(&Spec {
        m: ALUMINA,
        b1,
        b2: Some(b2),
        e,
        mu,
        step_factor: 1.0,
        tangential: TangentialModel::Coulomb,
        wall: None,
    });
    let expected = theory::oblique_impact(
        b1.impact_body(ALUMINA),
        b1.planar(),
        b2.impact_body(ALUMINA),
        b2.planar(),
        e,
        mu,
    );
    let measured = (
        planar_of(o.after[0].0, o.after[0].1),
        planar_of(o.after[1].0, o.after[1].1),
    );
    (measured, expected, o.wrong_pattern)
}

/// Runs the case.
pub fn run(ctx: &Ctx) -> CaseReport {
    let mut rep = CaseReport::new(
        "chung_ooi",
        "Chung & Ooi (2011) benchmark tests 1-8 on spheres (L = 0) and on a rod end-on (L > 0)",
    );
    let fast = ctx.fast;
    let z = Vector::Z;
    let mut wrong_total = 0usize;

    // ---- Test 1: two identical spheres, elastic, each at 10 m/s towards the other
    let t1_mats: &[(&str, Mat)] = if fast {
        &[("alumina", ALUMINA)]
    } else {
        &[("alumina", ALUMINA), ("cast iron", CAST_IRON)]
    };
    let mut t1_series = Vec::new();
    for (i, (name, m)) in t1_mats.iter().enumerate() {
        let spec = Spec {
            m: *m,
            b1: Ball::sphere(0.010, -z * 10.0, Vector::ZERO),
            b2: Some(Ball::sphere(0.010, z * 10.0, Vector::ZERO)),
            e: 1.0,
            mu: 0.0,
            step_factor: 1.0,
            tangential: TangentialModel::Coulomb,
            wall: None,
        };
        let o = collide(&spec);
        wrong_total += o.wrong_pattern;
        hertz_rows(
            &mut rep,
            &format!("T1 {name}, two spheres R = 10 mm, 2×10 m/s"),
            &spec,
            &o,
        );
        let m1 = spec.b1.mass(*m);
        let k = hertz_k(*m, 0.010, 0.010);
        t1_series.extend(force_series(name, i, &o, 0.5 * m1, k, 20.0, 1e-6));
    }
    rep.plot(
        ctx,
        "chung_ooi_test1.png",
        "Test 1: normal force against time, two identical spheres (R = 10 mm) meeting at 2×10 m/s, e = 1.",
        ("Chung & Ooi test 1: elastic impact of two identical spheres", "time t (µs)", "normal force F (kN)"),
        &t1_series,
    );

    // ---- Test 2: sphere on a plane of the same material, elastic, 0.2 m/s
    let t2_mats: &[(&str, Mat)] = if fast {
        &[("Al alloy", AL_ALLOY)]
    } else {
        &[("Al alloy", AL_ALLOY), ("Mg alloy", MG_ALLOY)]
    };
    let mut t2_series = Vec::new();
    for (i, (name, m)) in t2_mats.iter().enumerate() {
        let spec = Spec {
            m: *m,
            b1: Ball::sphere(0.10, -z * 0.2, Vector::ZERO),
            b2: None,
            e: 1.0,
            mu: 0.0,
            step_factor: 1.0,
            tangential: TangentialModel::Coulomb,
            wall: None,
        };
        let o = collide(&spec);
        wrong_total += o.wrong_pattern;
        hertz_rows(
            &mut rep,
            &format!("T2 {name}, sphere R = 0.1 m on plane, 0.2 m/s"),
            &spec,
            &o,
        );
        let k = hertz_k(*m, 0.10, f64::INFINITY);
        t2_series.extend(force_series(name, i, &o, spec.b1.mass(*m), k, 0.2, 1e-6));
    }
    rep.plot(
        ctx,
        "chung_ooi_test2.png",
        "Test 2: normal force against time, sphere (R = 0.1 m) on a plane of the same material at 0.2 m/s, e = 1.",
        ("Chung & Ooi test 2: elastic impact of a sphere on a plane", "time t (µs)", "normal force F (kN)"),
        &t2_series,
    );

    // ---- Test 3: restitution, sphere R = 2.5 mm at 3.9 m/s on a plane
    let t3_es: &[f64] = if fast {
        &[0.6]
    } else {
        &[0.2, 0.4, 0.6, 0.8, 1.0]
    };
    let t3_mats: &[(&str, Mat)] = if fast {
        &[("alumina", ALUMINA)]
    } else {
        &[("alumina", ALUMINA), ("cast iron", CAST_IRON)]
    };
    let mut t3_series = Vec::new();
    for (i, (name, m)) in t3_mats.iter().enumerate() {
        let mut pts = Vec::new();
        for &e in t3_es {
            let spec = Spec {
                m: *m,
                b1: Ball::sphere(0.0025, -z * 3.9, Vector::ZERO),
                b2: None,
                e,
                mu: 0.0,
                step_factor: 1.0,
                tangential: TangentialModel::Coulomb,
                wall: None,
            };
            let o = collide(&spec);
            wrong_total += o.wrong_pattern;
            let measured = o.after[0].0.z / 3.9;
            rep.push(
                Row::new(
                    format!("T3 {name}, e = {e}: rebound ratio"),
                    measured,
                    e,
                    Check::Rel(0.01),
                )
                .src("input e"),
            );
            if (measured / e - 1.0).abs() > 0.01 {
                // off by more than the tolerance: is it the step? the same at Δt/2 and Δt/4
                for f in [0.5, 0.25] {
                    let o = collide(&Spec {
                        step_factor: f,
                        tangential: TangentialModel::Coulomb,
                        wall: None,
                        ..spec
                    });
                    rep.push(Row::report(
                        format!("T3 {name}, e = {e}: rebound ratio at {f} × the automatic step"),
                        o.after[0].0.z / 3.9,
                    ));
                }
            }
            pts.push((e, measured));
        }
        t3_series.push(series(&format!("{name}, model"), i, false, pts));
    }
    t3_series.push(series(
        "measured = input",
        3,
        true,
        vec![(0.2, 0.2), (1.0, 1.0)],
    ));
    if !fast {
        rep.plot(
            ctx,
            "chung_ooi_test3.png",
            "Test 3: measured rebound ratio against the input coefficient of restitution, sphere R = 2.5 mm at 3.9 m/s on a plane.",
            ("Chung & Ooi test 3: coefficient of restitution", "input e", "measured rebound ratio"),
            &t3_series,
        );
    }

    // ---- Test 4: oblique impact at 3.9 m/s, incidence 5-85°, alumina, μ = 0.092, e = 0.98;
    // and the same for a rod end-on (L = 10 mm, r = 2.5 mm)
    let angles: Vec<f64> = if fast {
        vec![10.0, 60.0]
    } else {
        (1..=17).map(|i| 5.0 * i as f64).collect()
    };
    let (e4, mu4, v4, r4) = (0.98, 0.092, 3.9, 0.0025);
    let rod_len = 0.010;
    let mut t4 = [
        (Vec::new(), Vec::new(), Vec::new()),
        (Vec::new(), Vec::new(), Vec::new()),
    ];
    let mut t4_exp = [
        (Vec::new(), Vec::new(), Vec::new()),
        (Vec::new(), Vec::new(), Vec::new()),
    ];
    for (which, len) in [(0usize, 0.0), (1, rod_len)] {
        let body_name = if which == 0 { "sphere" } else { "rod end-on" };
        for &deg in &angles {
            let t = deg.to_radians();
            let b = Ball {
                r: r4,
                len,
                v: Vector::new(v4 * t.sin(), 0.0, -v4 * t.cos()),
                w: Vector::ZERO,
            };
            let (got, exp) = oblique_wall(ALUMINA, b, e4, mu4);
            let vt0 = b.v.x;
            let arm = b.impact_body(ALUMINA).arm;
            rep.push(
                Row::new(
                    format!("T4 {body_name}, {deg}°: tangential restitution v_t'/v_t"),
                    got.vt / vt0,
                    exp.vt / vt0,
                    Check::Abs(0.01),
                )
                .src("rigid-body impulse, Coulomb"),
            );
            rep.push(
                Row::new(
                    format!("T4 {body_name}, {deg}°: spin ω' a/v (a = lever arm)"),
                    got.w * arm / v4,
                    exp.w * arm / v4,
                    Check::Abs(0.01),
                )
                .src("rigid-body impulse, Coulomb"),
            );
            let ib = b.impact_body(ALUMINA);
            let rebound = |p: Planar| (contact_velocity_1(ib, p) / p.vn).atan().to_degrees();
            let series_m = &mut t4[which];
            series_m.0.push((deg, got.vt / vt0));
            series_m.1.push((deg, got.w));
            series_m.2.push((deg, rebound(got)));
            let series_e = &mut t4_exp[which];
            series_e.0.push((deg, exp.vt / vt0));
            series_e.1.push((deg, exp.w));
            series_e.2.push((deg, rebound(exp)));
        }
    }
    let sliding_limit = (3.5 * mu4 * (1.0 + e4)).atan().to_degrees();
    rep.notes.push(format!(
        "Test 4: gross sliding starts (rigid-body theory, solid sphere) at tan θ = (7/2) μ (1+e), \
         θ = {}°; for the rod end-on (lever arm a = L/2 + r = {} mm, I_x) at tan θ = μ (1+e) (1 + m a²/I_x) = {}°.",
        num(sliding_limit),
        num((0.5 * rod_len + r4) * 1e3),
        num({
            let ib = Ball {
                r: r4,
                len: rod_len,
                v: Vector::ZERO,
                w: Vector::ZERO,
            }
            .impact_body(ALUMINA);
            (mu4 * (1.0 + e4) * (1.0 + ib.mass * ib.arm * ib.arm / ib.inertia))
                .atan()
                .to_degrees()
        })
    ));
    if ctx.out.is_some() {
        type Triple = (Vec<(f64, f64)>, Vec<(f64, f64)>, Vec<(f64, f64)>);
        let mk = |sel: fn(&Triple) -> Vec<(f64, f64)>| -> Vec<Series> {
            vec![
                series("sphere, model", 0, false, sel(&t4[0])),
                series("sphere, rigid body", 2, true, sel(&t4_exp[0])),
                series("rod end-on, model", 1, false, sel(&t4[1])),
                series("rod end-on, rigid body", 3, true, sel(&t4_exp[1])),
            ]
        };
        rep.plot(
            ctx,
            "chung_ooi_test4_restitution.png",
            "Test 4: tangential coefficient of restitution v_t'/v_t against the incident angle (alumina, 3.9 m/s, μ = 0.092, e = 0.98).",
            ("Chung & Ooi test 4: tangential restitution", "incident angle (°)", "v_t' / v_t"),
            &mk(|s| s.0.clone()),
        );
        rep.plot(
            ctx,
            "chung_ooi_test4_spin.png",
            "Test 4: rebound angular velocity against the incident angle.",
            (
                "Chung & Ooi test 4: rebound angular velocity",
                "incident angle (°)",
                "ω' (rad/s)",
            ),
            &mk(|s| s.1.clone()),
        );
        rep.plot(
            ctx,
            "chung_ooi_test4_angle.png",
            "Test 4: rebound angle of the contact point, atan(u'/v_n'), against the incident angle.",
            ("Chung & Ooi test 4: rebound angle of the contact point", "incident angle (°)", "rebound angle (°)"),
            &mk(|s| s.2.clone()),
        );
    }

    // ---- Test 5: constant normal velocity 5 m/s, tangential velocity varied, μ = 0.3, e = 1,
    // normalised axes Ψ1 = v_t/(μ v_n), Ψ2 = u'/(μ v_n'), Ω = a ω'/(μ v_n)
    let psis: &[f64] = if fast {
        &[2.0, 10.0]
    } else {
        &[
            0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0, 12.0, 14.0,
        ]
    };
    let (mu5, vn5, e5) = (0.3, 5.0, 1.0);
    let mut t5 = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for &psi in psis {
        let b = Ball::sphere(
            0.0025,
            Vector::new(psi * mu5 * vn5, 0.0, -vn5),
            Vector::ZERO,
        );
        let (got, exp) = oblique_wall(ALUMINA, b, e5, mu5);
        let ib = b.impact_body(ALUMINA);
        let psi2 = |p: Planar| contact_velocity_1(ib, p) / (mu5 * p.vn);
        let omega = |p: Planar| ib.arm * p.w / (mu5 * vn5);
        rep.push(
            Row::new(
                format!("T5 Ψ1 = {psi}: recoil Ψ2 = u'/(μ v_n')"),
                psi2(got),
                psi2(exp),
                Check::Abs(0.02),
            )
            .src("rigid-body impulse, Coulomb"),
        );
        rep.push(
            Row::new(
                format!("T5 Ψ1 = {psi}: spin r ω'/(μ v_n)"),
                omega(got),
                omega(exp),
                Check::Abs(0.02),
            )
            .src("rigid-body impulse, Coulomb"),
        );
        t5.0.push((psi, psi2(got)));
        t5.1.push((psi, psi2(exp)));
        t5.2.push((psi, omega(got)));
        t5.3.push((psi, omega(exp)));
    }
    if !fast {
        rep.panels(
            ctx,
            "chung_ooi_test5.png",
            "Test 5 (normalised axes of Maw, Barber & Fawcett): recoil Ψ2 and spin against the normalised incident angle Ψ1 = v_t/(μ v_n), \
             alumina sphere R = 2.5 mm, v_n = 5 m/s, μ = 0.3, e = 1. No tangential compliance: Ψ2 = 0 while the contact sticks (no reversal).",
            ("Chung & Ooi test 5: normalised recoil and spin", "normalised incident angle Ψ1 = v_t/(μ v_n)", "normalised value"),
            &[
                (
                    "recoil Ψ2 = u'/(μ v_n')".to_string(),
                    vec![series("model", 0, false, t5.0.clone()), series("rigid body", 3, true, t5.1.clone())],
                ),
                (
                    "spin r ω'/(μ v_n)".to_string(),
                    vec![series("model", 0, false, t5.2.clone()), series("rigid body", 3, true, t5.3.clone())],
                ),
            ],
        );
    }

    // ---- Tests 6-8: spin, R = 0.1 m, v_n = 0.2 m/s, μ = 0.4, e = 0.5
    let (mu6, e6, vn6, r6) = (0.4, 0.5, 0.2, 0.10);
    let tans: &[f64] = if fast {
        &[4.0]
    } else {
        &[0.5, 1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 10.0]
    };
    let mut panels: Vec<(String, Vec<Series>)> = Vec::new();
    // Test 6: a spinning sphere (contact point moving at u0 = v_n tan θ, centre at rest
    // tangentially) onto the wall
    let mut t6 = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for &tn in tans {
        let u0 = vn6 * tn;
        let b = Ball::sphere(r6, -z * vn6, Vector::new(0.0, -u0 / r6, 0.0));
        let (got, exp) = oblique_wall(ALUMINA, b, e6, mu6);
        let scale = u0.max(vn6);
        rep.push(
            Row::new(
                format!("T6 tan θ = {tn}: v_t' (m/s)"),
                got.vt,
                exp.vt,
                Check::Abs(0.01 * scale),
            )
            .src("rigid-body impulse, Coulomb"),
        );
        rep.push(
            Row::new(
                format!("T6 tan θ = {tn}: r ω' (m/s)"),
                got.w * r6,
                exp.w * r6,
                Check::Abs(0.01 * scale),
            )
            .src("rigid-body impulse, Coulomb"),
        );
        t6.0.push((tn, got.vt / u0));
        t6.1.push((tn, exp.vt / u0));
        t6.2.push((tn, got.w * r6 / u0));
        t6.3.push((tn, exp.w * r6 / u0));
    }
    panels.push((
        "T6: spinning sphere on a wall".into(),
        vec![
            series("v_t'/u0, model", 0, false, t6.0),
            series("v_t'/u0, rigid body", 2, true, t6.1),
            series("r ω'/u0, model", 1, false, t6.2),
            series("r ω'/u0, rigid body", 3, true, t6.3),
        ],
    ));
    // Test 7: two identical spheres, each at v_n towards the other, spinning; counter-rotating
    // (surfaces move together at the contact: no slip) and co-rotating (slip 2 ω r)
    let mut t7 = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for &tn in tans {
        let w0 = vn6 * tn / r6;
        for (sense, w2) in [("counter-rotating", -w0), ("co-rotating", w0)] {
            let b1 = Ball::sphere(r6, -z * vn6, Vector::new(0.0, w0, 0.0));
            let b2 = Ball::sphere(r6, z * vn6, Vector::new(0.0, w2, 0.0));
            let ((g1, g2), (e1, e2), wrong) = oblique_pair(b1, b2, e6, mu6);
            wrong_total += wrong;
            let scale = (w0 * r6).max(vn6);
            for (q, got, exp) in [
                ("sphere 1 v_t' (m/s)", g1.vt, e1.vt),
                ("sphere 1 r ω' (m/s)", g1.w * r6, e1.w * r6),
                ("sphere 2 v_t' (m/s)", g2.vt, e2.vt),
                ("sphere 2 r ω' (m/s)", g2.w * r6, e2.w * r6),
            ] {
                rep.push(
                    Row::new(
                        format!("T7 {sense}, ω0 = {} rad/s: {q}", num(w0)),
                        got,
                        exp,
                        Check::Abs(0.01 * scale),
                    )
                    .src("rigid-body impulse, Coulomb"),
                );
            }
            if sense == "co-rotating" {
                t7.0.push((tn, g1.w / w0));
                t7.1.push((tn, e1.w / w0));
                t7.2.push((tn, g1.vt / (w0 * r6)));
                t7.3.push((tn, e1.vt / (w0 * r6)));
            }
        }
    }
    panels.push((
        "T7: two spheres, co-rotating".into(),
        vec![
            series("ω1'/ω0, model", 0, false, t7.0),
            series("ω1'/ω0, rigid body", 2, true, t7.1),
            series("v_t1'/(ω0 r), model", 1, false, t7.2),
            series("v_t1'/(ω0 r), rigid body", 3, true, t7.3),
        ],
    ));
    // Test 8: a spinning sphere R = 0.1 m onto a resting sphere R = 0.2 m
    let mut t8: (Pts, Pts) = (Vec::new(), Vec::new());
    for &tn in tans {
        let u0 = vn6 * tn;
        let b1 = Ball::sphere(r6, -z * vn6, Vector::new(0.0, -u0 / r6, 0.0));
        let b2 = Ball::sphere(2.0 * r6, Vector::ZERO, Vector::ZERO);
        let ((g1, g2), (e1, e2), wrong) = oblique_pair(b1, b2, e6, mu6);
        wrong_total += wrong;
        let scale = u0.max(vn6);
        for (q, got, exp) in [
            ("small sphere v_t' (m/s)", g1.vt, e1.vt),
            ("small sphere r1 ω' (m/s)", g1.w * r6, e1.w * r6),
            ("large sphere v_t' (m/s)", g2.vt, e2.vt),
            ("large sphere r2 ω' (m/s)", g2.w * 2.0 * r6, e2.w * 2.0 * r6),
        ] {
            rep.push(
                Row::new(
                    format!("T8 tan θ = {tn}: {q}"),
                    got,
                    exp,
                    Check::Abs(0.01 * scale),
                )
                .src("rigid-body impulse, Coulomb"),
            );
        }
        let ib1 = b1.impact_body(ALUMINA);
        let ib2 = b2.impact_body(ALUMINA);
        let slip = |p1: Planar, p2: Planar| {
            ((p1.vt - p1.w * ib1.arm) - (p2.vt + p2.w * ib2.arm)) / (p1.vn - p2.vn)
        };
        t8.0.push((tn, slip(g1, g2)));
        t8.1.push((tn, slip(e1, e2)));
    }
    panels.push((
        "T8: spheres R and 2R".into(),
        vec![
            series("tan recoil angle, model", 0, false, t8.0),
            series("tan recoil angle, rigid body", 2, true, t8.1),
        ],
    ));
    if !fast {
        let files = [
            (
                "chung_ooi_test6.png",
                "Test 6: a spinning sphere (alumina, R = 0.1 m, centre not moving tangentially, contact point at u0 = v_n tan θ) \
                 onto a wall at v_n = 0.2 m/s, μ = 0.4, e = 0.5: final tangential velocity and spin over u0.",
                "Chung & Ooi test 6: spinning sphere on a wall",
                "v_t'/u0, r ω'/u0",
            ),
            (
                "chung_ooi_test7.png",
                "Test 7: two identical co-rotating spheres (R = 0.1 m) meeting at 2×0.2 m/s with spin ω0 (tan θ = ω0 r/v_n), \
                 μ = 0.4, e = 0.5: sphere 1's final spin and tangential velocity. (Counter-rotating spheres do not slip: see the table.)",
                "Chung & Ooi test 7: two identical spinning spheres",
                "ω1'/ω0, v_t1'/(ω0 r)",
            ),
            (
                "chung_ooi_test8.png",
                "Test 8: a spinning sphere (R = 0.1 m) onto a resting sphere of radius 0.2 m at 0.2 m/s, μ = 0.4, e = 0.5: \
                 tangent of the recoil angle of the relative contact-point velocity against the tangent of the incident angle.",
                "Chung & Ooi test 8: spheres of radius R and 2R",
                "tan of the recoil angle",
            ),
        ];
        for ((file, caption, title, y), (_, s)) in files.iter().zip(&panels) {
            rep.plot(
                ctx,
                file,
                caption,
                (title, "tan θ of the incident contact-point velocity", y),
                s,
            );
        }
    }

    // ---- the rod (L = 10 mm, r = 2.5 mm) end-on: normal impact against Hertz and e
    let rod = |v: f64| Ball {
        r: 0.0025,
        len: rod_len,
        v: -z * v,
        w: Vector::ZERO,
    };
    let spec = Spec {
        m: ALUMINA,
        b1: rod(3.9),
        b2: None,
        e: 1.0,
        mu: 0.0,
        step_factor: 1.0,
        tangential: TangentialModel::Coulomb,
        wall: None,
    };
    let o = collide(&spec);
    wrong_total += o.wrong_pattern;
    hertz_rows(&mut rep, "rod L = 10 mm end-on, 3.9 m/s", &spec, &o);
    for &e in if fast {
        &[0.6][..]
    } else {
        &[0.2, 0.6, 0.9][..]
    } {
        let o = collide(&Spec {
            m: ALUMINA,
            b1: rod(3.9),
            b2: None,
            e,
            mu: 0.0,
            step_factor: 1.0,
            tangential: TangentialModel::Coulomb,
            wall: None,
        });
        wrong_total += o.wrong_pattern;
        rep.push(
            Row::new(
                format!("rod end-on, e = {e}: rebound ratio"),
                o.after[0].0.z / 3.9,
                e,
                Check::Rel(0.01),
            )
            .src("input e"),
        );
    }
    rep.push(
        Row::new(
            "contact steps in another pattern than cap on wall / cap on cap",
            wrong_total as f64,
            0.0,
            Check::AtMost,
        )
        .src("L = 0: only cap patterns"),
    );
    rep
}
