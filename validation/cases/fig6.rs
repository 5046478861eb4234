//! Case 2, Fig 6: the inclined-cylinder constant k of eq 14 against the crossing angle and its
//! 90° limit, against the crossed-cylinder limit of Hertz theory and an independent solution
//! of eqs 14-19 (quadrature of eqs 15 and 17, own root of eq 19). Where eq 14 gives way to the
//! parallel law is measured, with the forces of every configuration, in `force_map`.

use super::theory::{self, Mat, ACRYLIC, BRASS};
use super::{num, series, CaseReport, Check, Ctx, Row};
use rapier_rods::contact::stiffness::{effective_modulus, inclined_cylinder_stiffness};
use std::f64::consts::PI;

fn e_star(m: Mat) -> f64 {
    effective_modulus(m.e, m.nu, m.e, m.nu)
}

fn crate_k(m: Mat, theta: f64) -> f64 {
    inclined_cylinder_stiffness(theory::R, theory::R, e_star(m), theta)
}

/// Runs the case.
pub fn run(ctx: &Ctx) -> CaseReport {
    let mut rep = CaseReport::new(
        "fig6",
        "Fig 6: inclined-cylinder constant of eq 14 against the crossing angle",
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
    }
    rep
}
