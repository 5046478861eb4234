//! Case 5: one brass rod on the paper's 30° ABS chute: sliding (axis along the slope),
//! rolling (axis across it) and held by friction above tan 30°, under the paper's Coulomb
//! law (eq 7) and under the Mindlin tangential spring.

use super::theory::{self, ABS, BRASS};
use super::{num, series, CaseReport, Check, Ctx, Row};
use rapier_rods::contact::TangentialModel;
use rapier_rods::prelude::*;

/// The slope (rad).
pub const SLOPE: f64 = 30.0 * std::f64::consts::PI / 180.0;
/// Gravity (m/s²).
pub const G: f64 = 9.81;

/// How the rod lies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Lie {
    /// Axis along the slope (x): slides.
    Along,
    /// Axis across the slope (y): rolls.
    Across,
}

/// The analytic acceleration down the slope (m/s²).
pub fn analytic_acceleration(lie: Lie, mu: f64) -> f64 {
    let (s, c) = (SLOPE.sin(), SLOPE.cos());
    match lie {
        Lie::Along => (G * (s - mu * c)).max(0.0),
        Lie::Across => {
            let m = theory::rod_mass(theory::R, theory::L, BRASS.rho);
            let iz = theory::rod_inertia(theory::R, theory::L, BRASS.rho).1;
            G * s / (1.0 + iz / (m * theory::R * theory::R))
        }
    }
}

/// A rod on the chute, at the static overlap of the line law, at rest.
pub fn world(lie: Lie, mu: f64, stock: bool, tangential: TangentialModel) -> (RodWorld, RodHandle) {
    let mut materials = MaterialSet::paper();
    materials
        .set_default_pair(PairProperties {
            tangential,
            ..PairProperties::new(mu, 0.6)
        })
        .unwrap();
    let brass = materials.id("brass").unwrap();
    let abs = materials.id("abs").unwrap();
    let mut w = RodWorld::new(materials);
    w.set_gravity(Vector::new(G * SLOPE.sin(), 0.0, -G * SLOPE.cos()))
        .unwrap();
    w.insert_wall(WallBuilder::plane(Vector::ZERO, Vector::Z, abs))
        .unwrap();
    let m = theory::rod_mass(theory::R, theory::L, BRASS.rho);
    let k = theory::eq4_k(
        theory::L,
        theory::R,
        theory::compliance(BRASS) + theory::compliance(ABS),
        theory::MAX_LINE_LOAD,
    )
    .0;
    let z0 = if stock {
        theory::R
    } else {
        theory::R - m * G * SLOPE.cos() / k
    };
    let axis = match lie {
        Lie::Along => Vector::X,
        Lie::Across => Vector::Y,
    };
    let rod = w
        .insert_rod(
            RodBuilder::new(theory::R, theory::L, brass)
                .axis(axis)
                .translation(Vector::new(0.0, 0.0, z0)),
        )
        .unwrap();
    if stock {
        w.use_stock_contacts();
    } else {
        w.use_auto_time_step().unwrap();
    }
    (w, rod)
}

/// Runs for `duration` s: samples of (t, x) every `every` s, and the final x, v_x, ω_y, Δt.
pub fn slide(
    lie: Lie,
    mu: f64,
    duration: f64,
    stock: bool,
    tangential: TangentialModel,
) -> (Vec<(f64, f64)>, f64, f64, f64, f64) {
    let (mut w, rod) = world(lie, mu, stock, tangential);
    let every = duration / 100.0;
    let mut pts = vec![(0.0, 0.0)];
    let mut next = every;
    while w.time() < duration - 1e-12 {
        w.step();
        if w.time() >= next - 1e-12 {
            pts.push((w.time(), w.rod_body(rod).translation().x));
            next += every;
        }
    }
    let rb = w.rod_body(rod);
    (
        pts,
        rb.translation().x,
        rb.linvel().x,
        rb.angvel().y,
        w.time_step(),
    )
}

/// Runs the case.
pub fn run(ctx: &Ctx) -> CaseReport {
    let mut rep = CaseReport::new(
        "incline",
        "One brass rod on the 30° ABS chute: sliding, rolling, held by friction",
    );
    let t_end = if ctx.fast { 0.05 } else { 0.2 };
    let mut plot = Vec::new();
    let mut dt = 0.0;
    for (k, (tangential, law)) in [
        (TangentialModel::Coulomb, "Coulomb (eq 7)"),
        (TangentialModel::Mindlin, "Mindlin"),
    ]
    .into_iter()
    .enumerate()
    {
        // sliding
        let (pts, x, _, _, step) = slide(Lie::Along, 0.3, t_end, false, tangential);
        dt = step;
        let a = analytic_acceleration(Lie::Along, 0.3);
        rep.push(
            Row::new(
                format!("{law}: sliding (axis along the slope, μ = 0.3): x at t = {t_end} s (m)"),
                x,
                0.5 * a * t_end * t_end,
                Check::Rel(0.02),
            )
            .src("½ g (sin θ - μ cos θ) t²"),
        );
        // rolling: tan 30° = 0.577 <= 3 μ = 0.9, so the rod rolls without slip
        let (rolled, x, vx, wy, _) = slide(Lie::Across, 0.3, t_end, false, tangential);
        let a_roll = analytic_acceleration(Lie::Across, 0.3);
        rep.push(
            Row::new(
                format!("{law}: rolling (axis across the slope, μ = 0.3): x at t = {t_end} s (m)"),
                x,
                0.5 * a_roll * t_end * t_end,
                Check::Rel(0.02),
            )
            .src("a = g sin θ / (1 + I_axis/(m r²)) ≈ 2/3 g sin θ"),
        );
        rep.push(
            Row::new(
                format!("{law}: rolling: ω r at t = {t_end} s vs v (m/s), no slip"),
                wy * theory::R,
                vx,
                Check::Rel(0.01),
            )
            .src("rolling without slip"),
        );
        if k == 0 {
            plot.push(series("sliding, Coulomb", 0, false, pts.clone()));
            plot.push(series(
                "sliding, ½ g (sin θ - μ cos θ) t²",
                2,
                true,
                pts.iter().map(|&(t, _)| (t, 0.5 * a * t * t)).collect(),
            ));
            plot.push(series("rolling, Coulomb", 1, false, rolled.clone()));
            plot.push(series(
                "rolling, g sin θ/(1 + I/(m r²)) t²/2",
                3,
                true,
                rolled
                    .iter()
                    .map(|&(t, _)| (t, 0.5 * a_roll * t * t))
                    .collect(),
            ));
        }
    }
    // held: eq 7 creeps at the slip one step of gravity builds; the Mindlin spring holds
    let (pts, x, _, _, dt_held) = slide(Lie::Along, 0.7, t_end, false, TangentialModel::Coulomb);
    let creep = G * SLOPE.sin() * dt_held;
    // held means held: static friction (μ = 0.7 > tan 30°) keeps the rod where it is, far
    // below the 1e-3 of the frictionless slide; the creep of eq 7's one-step stick limit is
    // shown beside it, not judged (it is the model's own rule)
    let frictionless = 0.5 * G * SLOPE.sin() * t_end * t_end;
    rep.push(
        Row::new(
            format!("Coulomb (eq 7): held (μ = 0.7 > tan 30°): |x| at t = {t_end} s (m)"),
            x.abs(),
            1e-3 * frictionless,
            Check::AtMost,
        )
        .src("static friction: 1e-3 of the frictionless slide ½ g sin θ t²"),
    );
    rep.push(Row::report(
        "Coulomb (eq 7): held: |x| / (g sin θ Δt t), the creep of the one-step stick limit",
        x.abs() / (creep * t_end),
    ));
    plot.push(series("held, μ = 0.7, Coulomb", 4, false, pts));
    let steps = if ctx.fast { 100_000 } else { 1_000_000 };
    let (mut w, rod) = world(Lie::Along, 0.7, false, TangentialModel::Mindlin);
    for _ in 0..steps / 2 {
        w.step();
    }
    let x_mid = w.rod_body(rod).translation().x;
    for _ in 0..steps / 2 {
        w.step();
    }
    let rb = w.rod_body(rod);
    rep.push(
        Row::new(
            format!(
                "Mindlin: held (μ = 0.7): |Δx| over the second half of {steps} steps (m; eq 7 would creep {} m)",
                num(creep * w.time() * 0.5)
            ),
            (rb.translation().x - x_mid).abs(),
            1e-12,
            Check::AtMost,
        )
        .src("static friction: no creep"),
    );
    rep.push(
        Row::new(
            format!("Mindlin: held (μ = 0.7): |v| after {steps} steps (m/s)"),
            rb.linvel().length(),
            1e-9,
            Check::AtMost,
        )
        .src("static friction: at rest"),
    );
    let m = theory::rod_mass(theory::R, theory::L, BRASS.rho);
    let iz = theory::rod_inertia(theory::R, theory::L, BRASS.rho).1;
    rep.notes.push(format!(
        "Brass rod r = {} mm, L = {} mm on ABS; gravity 9.81 (sin 30°, 0, -cos 30°) m/s², wall z = 0; \
         the rod starts at rest at the static overlap of the line law; step Δt = {} s (automatic). \
         Analytic accelerations: sliding {} m/s², rolling {} m/s² (I_axis/(m r²) = {}).",
        num(theory::R * 1e3),
        num(theory::L * 1e3),
        num(dt),
        num(analytic_acceleration(Lie::Along, 0.3)),
        num(analytic_acceleration(Lie::Across, 0.3)),
        num(iz / (m * theory::R * theory::R))
    ));
    rep.plot(
        ctx,
        "incline.png",
        "A brass rod on the 30° ABS chute: distance down the slope against time, model (solid) and analytic (dashed).",
        ("One rod on the 30° chute", "time t (s)", "distance down the slope x (m)"),
        &plot,
    );
    rep
}
