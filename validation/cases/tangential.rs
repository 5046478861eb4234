//! Case: the tangential spring with history (Mindlin) against measured oblique impacts, and
//! the paper's Coulomb law (eq 7) beside it.
//!
//! **Kharaz, Gorham & Salman (2001)**, the experiment behind Chung & Ooi's test 4: 5 mm alumina
//! spheres at 3.9 m/s on a thick soda-lime glass anvil, μ = 0.092, e = 0.98, incident angles
//! from the normal of 0.2° to 60°; the tangential coefficient of restitution of the centre
//! `v_t'/v_t`, the rebound angle of the centre and the rebound spin (their points as
//! digitised in the MFIX DEM05 benchmark, `validation/tangential/kharaz2001.csv`). At small
//! angles the contact sticks and the tangential compliance of the contact (the micro-slip
//! regime of Maw, Barber & Fawcett 1976) returns part of the tangential energy: v_t'/v_t is
//! above the rigid-body value 5/7 = 0.714 that a Coulomb-only model gives there; at large
//! angles the sphere slides throughout and both models follow rigid-body sliding.
//!
//! **Chung & Ooi test 6**: a sphere (R = 0.1 m) spinning onto a wall at constant normal
//! speed: with gross sliding, the Mindlin model must give the rigid-body Coulomb result.

use super::chung_ooi::{collide, planar_of, Ball, Spec, ALUMINA};
use super::theory::{self, ImpactBody, Mat, Planar};
use super::{num, series, CaseReport, Check, Ctx, Row};
use rapier_rods::contact::TangentialModel;
use rapier_rods::prelude::*;

/// Soda-lime glass, Kharaz's anvil (E and ν as in the MFIX DEM05 benchmark of the experiment).
pub const GLASS: Mat = Mat {
    e: 70e9,
    nu: 0.25,
    rho: 2500.0,
};

const DATA: &str = include_str!("../tangential/kharaz2001.csv");

/// The measured points: (quantity, incident angle in degrees, value).
fn data() -> Vec<(String, f64, f64)> {
    DATA.lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("quantity"))
        .filter_map(|l| {
            let mut f = l.split(',');
            Some((
                f.next()?.to_string(),
                f.next()?.parse().ok()?,
                f.next()?.parse().ok()?,
            ))
        })
        .collect()
}

/// The rebound of a 5 mm alumina sphere at 3.9 m/s on glass at `deg` from the normal.
fn kharaz_impact(deg: f64, tangential: TangentialModel) -> Planar {
    let t = deg.to_radians();
    let v = 3.9;
    let o = collide(&Spec {
        m: ALUMINA,
        b1: Ball::sphere(
            0.0025,
            Vector::new(v * t.sin(), 0.0, -v * t.cos()),
            Vector::ZERO,
        ),
        b2: None,
        e: 0.98,
        mu: 0.092,
        step_factor: 1.0,
        tangential,
        wall: Some(GLASS),
    });
    planar_of(o.after[0].0, o.after[0].1)
}

/// The quantity `q` of a rebound after an impact at `deg`.
fn quantity(q: &str, deg: f64, p: Planar) -> f64 {
    let vt0 = 3.9 * deg.to_radians().sin();
    match q {
        "et" => p.vt / vt0,
        "rebound" => (p.vt / p.vn).atan().to_degrees(),
        _ => p.w.abs(),
    }
}

/// Mass of the sphere (kg), E* and G* (Pa) of alumina on glass, by hand.
fn kharaz_constants() -> (f64, f64, f64) {
    let (a, g) = (ALUMINA, GLASS);
    let m = 4.0 / 3.0 * std::f64::consts::PI * 0.0025f64.powi(3) * a.rho;
    let es = 1.0 / ((1.0 - a.nu * a.nu) / a.e + (1.0 - g.nu * g.nu) / g.e);
    let shear = |x: Mat| x.e / (2.0 * (1.0 + x.nu));
    let gs = 1.0 / ((2.0 - a.nu) / shear(a) + (2.0 - g.nu) / shear(g));
    (m, es, gs)
}

/// The tolerance of quantity `q` against a measured value `measured`: the experiment's own
/// scatter and the digitising, and what a no-slip Mindlin spring can be asked to reproduce (it
/// has no micro-slip annulus). The rebound angle's is 10% of it, at most 2°: tan β' = (v_t'/v_t) tan θ / e_n carries v_t'/v_t's ±0.06 (about 8%
/// of its 0.7) into the angle, and a fixed 2° could not fail below a few degrees, where the
/// angles themselves are smaller.
fn tolerance(q: &str, measured: f64) -> Check {
    match q {
        "et" => Check::Abs(0.06),
        "rebound" => Check::Abs((0.1 * measured.abs()).min(2.0)),
        _ => Check::Rel(0.2),
    }
}

fn label(q: &str) -> &'static str {
    match q {
        "et" => "v_t'/v_t",
        "rebound" => "rebound angle (°)",
        _ => "rebound spin |ω'| (rad/s)",
    }
}

/// Runs the case.
pub fn run(ctx: &Ctx) -> CaseReport {
    let mut rep = CaseReport::new(
        "tangential",
        "Tangential history (Mindlin) against Kharaz et al. (2001) oblique impacts and Chung & Ooi test 6; eq 7 beside it",
    );
    let points: Vec<_> = data()
        .into_iter()
        .filter(|(_, deg, _)| !ctx.fast || *deg < 12.0 || (*deg > 45.0 && *deg < 55.0))
        .collect();
    let mut curves: Vec<[Vec<(f64, f64)>; 3]> = vec![Default::default(), Default::default()];
    // The no-slip Mindlin spring returns part of the tangential energy at small angles: its
    // v_t'/v_t rises above the rigid-body 5/7 as the angle closes, as measured; it overshoots
    // the measurements there (0.95 against 0.79 at 2°), which the model itself predicts (the
    // independent integration below): Kharaz's sphere also slips partially (the
    // Mindlin-Deresiewicz micro-slip annulus), which takes energy a no-slip spring does not.
    // Every point is judged against the measurements; those the no-slip spring misses in that
    // micro-slip range (below `micro_slip` degrees) fail, and are listed as findings about the
    // model in `tests/validation_fast.rs`'s KNOWN_FAILURES. Below that angle v_t'/v_t is also
    // checked against the integration of the same no-slip model.
    let micro_slip = 9.0;
    for (q, deg, measured) in &points {
        let mindlin = quantity(q, *deg, kharaz_impact(*deg, TangentialModel::Mindlin));
        let coulomb = quantity(q, *deg, kharaz_impact(*deg, TangentialModel::Coulomb));
        rep.push(
            Row::new(
                format!("Mindlin, {}° from the normal: {}", num(*deg), label(q)),
                mindlin,
                *measured,
                tolerance(q, *measured),
            )
            .src("Kharaz, Gorham & Salman 2001 (measured)"),
        );
        rep.push(Row::report(
            format!("Coulomb (eq 7), {}°: {}", num(*deg), label(q)),
            coulomb,
        ));
        if q == "et" && *deg < micro_slip {
            let (m, es, gs) = kharaz_constants();
            let model =
                theory::hertz_mindlin_tangential_restitution(0.0025, m, es, gs, 0.092, 3.9, *deg);
            rep.push(
                Row::new(
                    format!(
                        "Mindlin, {}°: v_t'/v_t against the no-slip Hertz-Mindlin ODE",
                        num(*deg)
                    ),
                    mindlin,
                    model,
                    Check::Abs(0.01),
                )
                .src("RK4 of Hertz + 8 G* a spring, Coulomb cap (theory.rs)"),
            );
            rep.push(
                Row::new(
                    format!(
                        "Mindlin, {}°: v_t'/v_t - 5/7 (tangential compliance; eq 7 gives 0; measured {})",
                        num(*deg),
                        num(measured - 5.0 / 7.0)
                    ),
                    mindlin - 5.0 / 7.0,
                    0.02,
                    Check::AtLeast,
                )
                .src("Kharaz 2001: v_t'/v_t above the rigid sticking 5/7 at small angles"),
            );
        }
        let k = ["et", "rebound", "omega"]
            .iter()
            .position(|x| x == q)
            .unwrap_or(2);
        curves[0][k].push((*deg, mindlin));
        curves[1][k].push((*deg, coulomb));
    }
    test6(&mut rep, ctx);
    if ctx.out.is_some() {
        let measured = data();
        for (k, (q, file, title, axis)) in [
            (
                "et",
                "tangential_kharaz_et.png",
                "tangential coefficient of restitution of the centre",
                "v_t' / v_t",
            ),
            (
                "rebound",
                "tangential_kharaz_rebound.png",
                "rebound angle of the centre",
                "rebound angle (°)",
            ),
            (
                "omega",
                "tangential_kharaz_spin.png",
                "rebound spin",
                "|ω'| (rad/s)",
            ),
        ]
        .into_iter()
        .enumerate()
        {
            let pts: Vec<(f64, f64)> = measured
                .iter()
                .filter(|m| m.0 == q)
                .map(|m| (m.1, m.2))
                .collect();
            let s = vec![
                series("measured (Kharaz et al. 2001)", 0, true, pts),
                series("Mindlin", 1, false, curves[0][k].clone()),
                series("Coulomb (eq 7)", 2, false, curves[1][k].clone()),
            ];
            rep.plot(
                ctx,
                file,
                &format!(
                    "5 mm alumina sphere at 3.9 m/s on soda-lime glass, μ = 0.092, e = 0.98: {title} against the incident angle, measured and modelled."
                ),
                (
                    &format!("Kharaz et al. (2001): {title}"),
                    "incident angle from the normal (°)",
                    axis,
                ),
                &s,
            );
        }
    }
    rep.notes.push(
        "Alumina E = 380 GPa, ν = 0.23, ρ = 4000 kg/m³; glass E = 70 GPa, ν = 0.25; μ = 0.092, \
         e = 0.98; the automatic step for the 3.9 m/s impact. Tolerances against the measured \
         points: ±0.06 on v_t'/v_t, 10% (at most 2°) on the rebound angle, ±20% on the spin (the scatter of \
         the digitised points and what a no-slip Mindlin spring, without Mindlin-Deresiewicz's \
         micro-slip annulus, can reproduce)."
            .to_string(),
    );
    rep
}

/// Chung & Ooi test 6: a sphere R = 0.1 m at v_n = 0.2 m/s, not moving tangentially, spinning
/// so that its contact point moves at v_n tan θ; μ = 0.4, e = 0.5. Where it slides throughout
/// (tan θ above 2 μ (1 + e) (1 + 1/K²) with K² = 2/5) the Mindlin model must give the
/// rigid-body Coulomb result.
fn test6(rep: &mut CaseReport, ctx: &Ctx) {
    let (r, vn, mu, e) = (0.1, 0.2, 0.4, 0.5);
    let sliding = mu * (1.0 + e) * 3.5;
    let tans: &[f64] = if ctx.fast {
        &[5.0]
    } else {
        &[4.5, 6.0, 8.0, 10.0]
    };
    for &tan in tans {
        assert!(tan > sliding);
        let w0 = vn * tan / r;
        let ball = Ball::sphere(r, Vector::new(0.0, 0.0, -vn), Vector::new(0.0, -w0, 0.0));
        let o = collide(&Spec {
            m: ALUMINA,
            b1: ball,
            b2: None,
            e,
            mu,
            step_factor: 1.0,
            tangential: TangentialModel::Mindlin,
            wall: None,
        });
        let got = planar_of(o.after[0].0, o.after[0].1);
        let (exp, _) = theory::oblique_impact(
            ball.impact_body(ALUMINA),
            ball.planar(),
            ImpactBody::WALL,
            Planar {
                vt: 0.0,
                vn: 0.0,
                w: 0.0,
            },
            e,
            mu,
        );
        let scale = vn.max(vn * tan);
        rep.push(
            Row::new(
                format!("T6 Mindlin, tan θ = {tan}: rebound tangential velocity (m/s)"),
                got.vt,
                exp.vt,
                Check::Abs(0.01 * scale),
            )
            .src("rigid-body impulse, Coulomb (gross sliding)"),
        );
        rep.push(
            Row::new(
                format!("T6 Mindlin, tan θ = {tan}: rebound spin ω' r (m/s)"),
                got.w * r,
                exp.w * r,
                Check::Abs(0.01 * scale),
            )
            .src("rigid-body impulse, Coulomb (gross sliding)"),
        );
    }
}
