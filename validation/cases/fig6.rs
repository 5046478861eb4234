//! Case 2, Fig 6: the inclined-cylinder constant k of eq 14 against the crossing angle, its
//! 90° limit, and where the model switches from the inclined law to the parallel (line) law.

use super::theory::{self, Mat, ACRYLIC, BRASS};
use super::{num, series, CaseReport, Check, Ctx, Row};
use rapier_rods::contact::geometry::RodAxis;
use rapier_rods::contact::law::rod_rod_forces;
use rapier_rods::contact::stiffness::{effective_modulus, inclined_cylinder_stiffness};
use rapier_rods::contact::{
    ContactEnd, ContactPattern, Kinematics, LawSettings, LineLaw, PairConstants,
};
use rapier_rods::prelude::Vector;
use std::f64::consts::PI;

const H: f64 = 0.5 * theory::L;

fn e_star(m: Mat) -> f64 {
    effective_modulus(m.e, m.nu, m.e, m.nu)
}

fn crate_k(m: Mat, theta: f64) -> f64 {
    inclined_cylinder_stiffness(theory::R, theory::R, e_star(m), theta)
}

fn pair(m: Mat) -> PairConstants {
    PairConstants {
        e_star: e_star(m),
        friction: 0.0,
        restitution: 1.0,
        damping_ratio: 0.0,
        alpha: 0.0,
        end: ContactEnd::NonTensile,
    }
}

fn body(c: Vector, m: Mat) -> Kinematics {
    Kinematics {
        inv_mass: 1.0 / theory::rod_mass(theory::R, theory::L, m.rho),
        ..Kinematics::immovable(c)
    }
}

const SETTINGS: LawSettings = LawSettings {
    line_law: LineLaw::Fitted {
        max_line_load: theory::MAX_LINE_LOAD,
    },
    dt: 1e-7,
};

/// The crate's contact of two rods crossing at `theta` through a common normal (z) with
/// overlap `delta`: (pattern, normal force).
fn crate_contact(m: Mat, theta: f64, delta: f64) -> (ContactPattern, f64) {
    let a = RodAxis {
        center: Vector::ZERO,
        axis: Vector::X,
        half_length: H,
        radius: theory::R,
    };
    let b = RodAxis {
        center: Vector::new(0.0, 0.0, 2.0 * theory::R - delta),
        axis: Vector::new(theta.cos(), theta.sin(), 0.0),
        half_length: H,
        radius: theory::R,
    };
    let f = rod_rod_forces(
        &a,
        &body(a.center, m),
        &b,
        &body(b.center, m),
        &pair(m),
        &SETTINGS,
    )
    .expect("the rods overlap");
    (f.pattern, f.normal_force)
}

/// The parallel law's force (N) for the crossing rods, by hand: the line law of eq 13 (fitted
/// slope over the common stretch of the axes, length 2h cos θ, the L of eq 13) applied to the
/// overlap profile through three samples, the stretch ends and the crossing point:
/// `2r - sqrt((h cos θ sin θ)² + (2r - δ)²)` at the ends, δ at the crossing, linear between,
/// positive part only; force = k ∫δ ds / stretch.
fn hand_line_force(m: Mat, theta: f64, delta: f64) -> f64 {
    let c = 2.0 * theory::R - delta;
    let half = H * theta.cos();
    let s = half * theta.sin();
    let end = 2.0 * theory::R - (s * s + c * c).sqrt();
    // one half of the stretch: from the crossing (depth δ) to an end (depth `end`)
    let half_integral = if end >= 0.0 {
        0.5 * half * (delta + end)
    } else {
        0.5 * delta * half * delta / (delta - end)
    };
    let stretch = 2.0 * half;
    theory::eq13_k(stretch, theory::R, m, theory::MAX_LINE_LOAD).0 * 2.0 * half_integral / stretch
}

/// The inclined law's force (N) by hand, eq 14.
fn hand_inclined_force(m: Mat, theta: f64, delta: f64) -> f64 {
    theory::eq14_k(theory::R, m, theta) * delta.powf(1.5)
}

/// The model's switch rule by hand (README, "Parallel or inclined"): parallel when the Hertz
/// ellipse of the crossing, semi-major axis sqrt(δ/(2A)) with A = (1 - cos θ)/(2r) for equal
/// rods (Johnson eq 4.3), is at least as long as the common stretch 2h cos θ.
fn hand_is_parallel(theta: f64, delta: f64) -> bool {
    let a = (0.5 * theta).sin().powi(2) / theory::R; // (1 - cos θ)/(2r)
    let semi = (delta / (2.0 * a)).sqrt();
    2.0 * semi >= 2.0 * H * theta.cos()
}

/// Bisection on θ in [lo, hi] (rad) for the change of `is_line`.
fn bisect(mut lo: f64, mut hi: f64, is_line: impl Fn(f64) -> bool) -> f64 {
    assert!(is_line(lo) && !is_line(hi), "no switch in the bracket");
    for _ in 0..200 {
        let mid = (lo * hi).sqrt();
        if is_line(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi / lo - 1.0 < 1e-13 {
            break;
        }
    }
    (lo * hi).sqrt()
}

/// Runs the case.
pub fn run(ctx: &Ctx) -> CaseReport {
    let mut rep = CaseReport::new(
        "fig6",
        "Fig 6: inclined-cylinder constant of eq 14 against the crossing angle; switch to the parallel law",
    );
    let mats = [("acrylic", ACRYLIC), ("brass", BRASS)];
    // 90° limit: crossed cylinders (Johnson §4.2)
    for (name, m) in mats {
        let limit = 2.0 / 3.0 * theory::R.sqrt() * m.e / (1.0 - m.nu * m.nu);
        rep.push(
            Row::new(
                format!("{name}: k at 90° (N/m^1.5)"),
                crate_k(m, 0.5 * PI),
                limit,
                Check::Rel(1e-9),
            )
            .src("(2/3) sqrt(r) E/(1-ν²), crossed cylinders (Johnson §4.2)"),
        );
    }
    // strictly growing as θ falls, on a grid from 90° down to 0.05°
    for (name, m) in mats {
        let mut grid: Vec<f64> = (0..=890).map(|i| 90.0 - 0.1 * i as f64).collect();
        grid.extend((1..=95).map(|i| 1.0 - 0.01 * i as f64));
        let mut bad = 0usize;
        let mut last = 0.0;
        for deg in &grid {
            let k = crate_k(m, deg.to_radians());
            if k <= last {
                bad += 1;
            }
            last = k;
        }
        rep.push(
            Row::new(
                format!(
                    "{name}: steps where k does not grow as θ falls (90° → 0.05°, {} angles)",
                    grid.len()
                ),
                bad as f64,
                0.0,
                Check::AtMost,
            )
            .src("Fig 6 (k rises as the ellipse lengthens)"),
        );
    }
    // eq 14-19 solved independently (quadrature, own root of eq 19)
    let check_angles: &[f64] = if ctx.fast {
        &[5.0, 45.0]
    } else {
        &[2.0, 5.0, 15.0, 30.0, 45.0, 60.0, 75.0]
    };
    let mut k_table = String::from(
        "k of eq 14 (N/m^1.5), the crate's and by hand (quadrature of eqs 15 and 17, eq 19 \
         solved by bisection):\n\n| θ (°) | factor (2K/πε)^-1.5 | acrylic, crate | acrylic, hand | brass, crate | brass, hand |\n\
         |---:|---:|---:|---:|---:|---:|\n",
    );
    for &deg in check_angles {
        let t = f64::to_radians(deg);
        let mut cells = Vec::new();
        for (name, m) in mats {
            let (kc, kh) = (crate_k(m, t), theory::eq14_k(theory::R, m, t));
            rep.push(
                Row::new(
                    format!("{name}: k at {deg}° (N/m^1.5)"),
                    kc,
                    kh,
                    Check::Rel(2e-6),
                )
                .src("eqs 14-19 by hand (own quadrature and root)"),
            );
            cells.push((kc, kh));
        }
        k_table.push_str(&format!(
            "| {deg} | {} | {} | {} | {} | {} |\n",
            num(theory::eq14_factor(t)),
            num(cells[0].0),
            num(cells[0].1),
            num(cells[1].0),
            num(cells[1].1)
        ));
    }
    rep.notes.push(k_table);

    // the switch between the inclined and the parallel law, real geometry
    let deltas: &[f64] = if ctx.fast {
        &[1e-7]
    } else {
        &[1e-8, 1e-7, 1e-6]
    };
    let (lo, hi) = (1e-9f64, 5f64.to_radians());
    let mut switch_table = String::from(
        "The parallel/inclined switch (two rods crossing through a common normal, their \
         centres on it):\n\n| material | δ (m) | switch θ (°), crate | by hand | F_inclined/F_parallel at the switch, crate | by hand |\n\
         |---|---:|---:|---:|---:|---:|\n",
    );
    for (name, m) in mats {
        for &delta in deltas {
            let crate_switch = bisect(lo, hi, |t| {
                crate_contact(m, t, delta).0 == ContactPattern::ParallelCylinders
            });
            let hand_switch = bisect(lo, hi, |t| hand_is_parallel(t, delta));
            rep.push(
                Row::new(
                    format!("{name}, δ = {delta:e} m: switch angle, parallel below (°)"),
                    crate_switch.to_degrees(),
                    hand_switch.to_degrees(),
                    Check::Rel(1e-6),
                )
                .src("ellipse major axis = common stretch (model's rule), by hand"),
            );
            let (f_below, f_above) = (
                crate_contact(m, crate_switch * (1.0 - 1e-9), delta).1,
                crate_contact(m, crate_switch * (1.0 + 1e-9), delta).1,
            );
            let hand_ratio =
                hand_inclined_force(m, hand_switch, delta) / hand_line_force(m, hand_switch, delta);
            rep.push(
                Row::new(
                    format!(
                        "{name}, δ = {delta:e} m: force ratio inclined/parallel across the switch"
                    ),
                    f_above / f_below,
                    hand_ratio,
                    Check::Rel(1e-5),
                )
                .src("eq 14 / eq 13 on the stretch, by hand"),
            );
            switch_table.push_str(&format!(
                "| {name} | {delta:e} | {} | {} | {} | {} |\n",
                num(crate_switch.to_degrees()),
                num(hand_switch.to_degrees()),
                num(f_above / f_below),
                num(hand_ratio)
            ));
        }
    }
    rep.notes.push(switch_table);
    rep.notes.push(
        "The model's rule (README, \"Parallel or inclined\"): the contact is a parallel line \
         contact when the Hertz ellipse of the crossing, major axis 2 sqrt(δ/2A) with \
         A = (1 - cos θ)/2r, would be at least as long as the common stretch of the axes \
         (2h cos θ here), so that eq 14, which grows without bound as θ closes, is never used \
         below that angle. The force is not continuous there: the ratio column is the jump. \
         The hand line force takes the overlap through the stretch ends and the crossing point \
         (piecewise linear, as the model documents) with the fitted eq 13 slope for the \
         stretch length."
            .to_string(),
    );

    if ctx.out.is_some() {
        // k against θ (log10 k; plot_lines has linear axes only)
        let mut s = Vec::new();
        for (i, (name, m)) in mats.iter().enumerate() {
            let pts: Vec<(f64, f64)> = (0..=178)
                .map(|j| {
                    let deg = 1.0 + 0.5 * j as f64;
                    (deg, crate_k(*m, deg.to_radians()).log10())
                })
                .collect();
            s.push(series(&format!("{name}, crate (eq 14)"), i, false, pts));
            let hand: Vec<(f64, f64)> = (0..=89)
                .map(|j| {
                    let deg = 1.0 + j as f64;
                    (deg, theory::eq14_k(theory::R, *m, deg.to_radians()).log10())
                })
                .collect();
            s.push(series(
                &format!("{name}, by hand (eqs 14-19)"),
                i + 2,
                true,
                hand,
            ));
            let limit = (2.0 / 3.0 * theory::R.sqrt() * m.e / (1.0 - m.nu * m.nu)).log10();
            s.push(series(
                &format!("{name}, 90° limit (2/3)√r E/(1-ν²)"),
                i + 4,
                true,
                vec![(1.0, limit), (90.0, limit)],
            ));
        }
        rep.plot(
            ctx,
            "fig6_k.png",
            "Fig 6 redrawn: log10 of the inclined-cylinder constant of eq 14 against the crossing \
             angle, acrylic and brass, r = 1.98 mm; the crate's table and the hand solution.",
            (
                "Eq 14: inclined-cylinder constant k against the crossing angle θ",
                "crossing angle θ (°)",
                "log10 k (k in N/m^1.5)",
            ),
            &s,
        );
        // forces of both laws at δ = 1e-7 m against θ, log-log
        let delta = 1e-7;
        let mut panels = Vec::new();
        for (name, m) in mats {
            let thetas: Vec<f64> = (0..=300)
                .map(|j| 10f64.powf(-3.0 + j as f64 * (90f64.log10() + 3.0) / 300.0))
                .collect();
            let line: Vec<(f64, f64)> = thetas
                .iter()
                .filter(|&&d| d <= 10.0)
                .filter_map(|&d| {
                    let f = hand_line_force(m, d.to_radians(), delta);
                    (f > 0.0).then(|| (d.log10(), f.log10()))
                })
                .collect();
            let incl: Vec<(f64, f64)> = thetas
                .iter()
                .map(|&d| {
                    (
                        d.log10(),
                        hand_inclined_force(m, d.to_radians(), delta).log10(),
                    )
                })
                .collect();
            let model: Vec<(f64, f64)> = thetas
                .iter()
                .map(|&d| (d.log10(), crate_contact(m, d.to_radians(), delta).1.log10()))
                .collect();
            let sw = bisect(lo, hi, |t| {
                crate_contact(m, t, delta).0 == ContactPattern::ParallelCylinders
            })
            .to_degrees()
            .log10();
            let (ymin, ymax) = model
                .iter()
                .chain(&line)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| {
                    (a.0.min(p.1), a.1.max(p.1))
                });
            panels.push((
                format!("{name}, δ = 1e-7 m"),
                vec![
                    series(
                        "parallel law (eq 13 on the stretch), θ ≤ 10°",
                        0,
                        false,
                        line,
                    ),
                    series(
                        "inclined law (eq 14; not used below the switch)",
                        1,
                        false,
                        incl,
                    ),
                    series("model", 2, true, model),
                    series(
                        &format!("switch, θ = {}°", num(10f64.powf(sw))),
                        3,
                        true,
                        vec![(sw, ymin), (sw, ymax)],
                    ),
                ],
            ));
        }
        rep.panels(
            ctx,
            "fig6_switch.png",
            "Normal force of the parallel law and of the inclined law for two crossing rods at \
             overlap δ = 1e-7 m against the crossing angle (log-log), and the model's force; \
             the vertical line marks where the model switches.",
            (
                "Parallel vs inclined law at δ = 1e-7 m (r = 1.98 mm, L = 117.04 mm)",
                "log10 θ (θ in °)",
                "log10 F (F in N)",
            ),
            &panels,
        );
    }
    rep
}
