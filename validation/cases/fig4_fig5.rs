//! Case 1, Figs 4 and 5: P against δ of eq 4 (cylinder on wall) and eq 13 (parallel
//! cylinders), the line through the origin the model uses (eq 5), its R² and slope.

use super::theory::{self, compliance, eq13_deflection, eq4_deflection, Mat, ABS, ACRYLIC, BRASS};
use super::{num, series, CaseReport, Check, Ctx, Row};
use rapier_rods::contact::stiffness::{
    effective_modulus, line_contact_deformation, line_contact_load, line_stiffness,
    line_stiffness_fit, DEFAULT_MAX_LINE_LOAD,
};

/// One of the four curves.
struct Curve {
    name: &'static str,
    /// Eq 4 (wall) or eq 13 (rod on rod).
    wall: bool,
    rod: Mat,
    other: Mat,
}

const CURVES: [Curve; 4] = [
    Curve {
        name: "acrylic on ABS (eq 4)",
        wall: true,
        rod: ACRYLIC,
        other: ABS,
    },
    Curve {
        name: "brass on ABS (eq 4)",
        wall: true,
        rod: BRASS,
        other: ABS,
    },
    Curve {
        name: "acrylic on acrylic (eq 13)",
        wall: false,
        rod: ACRYLIC,
        other: ACRYLIC,
    },
    Curve {
        name: "brass on brass (eq 13)",
        wall: false,
        rod: BRASS,
        other: BRASS,
    },
];

impl Curve {
    /// Eq 4 or 13 typed from the paper: δ (m) at load P (N), length `len`.
    fn delta(&self, p: f64, len: f64) -> f64 {
        if self.wall {
            eq4_deflection(
                p,
                len,
                theory::R,
                compliance(self.rod) + compliance(self.other),
            )
        } else {
            eq13_deflection(p, len, theory::R, self.rod)
        }
    }

    /// The crate's (effective radius, E*) for this pair.
    fn crate_params(&self) -> (f64, f64) {
        let es = effective_modulus(self.rod.e, self.rod.nu, self.other.e, self.other.nu);
        let re = if self.wall {
            theory::R
        } else {
            theory::R / 2.0
        };
        (re, es)
    }

    /// Hand LSQ slope and R² over line loads up to `q` (N/m).
    fn hand_fit(&self, q: f64) -> (f64, f64) {
        theory::lsq_through_origin(q * theory::L, 200, |p| self.delta(p, theory::L))
    }
}

/// Runs the case.
pub fn run(ctx: &Ctx) -> CaseReport {
    let mut rep = CaseReport::new(
        "fig4_fig5",
        "Figs 4-5: line contact P(δ) of eqs 4 and 13, and the fitted linear spring of eq 5",
    );
    let len = theory::L;
    let p_max = DEFAULT_MAX_LINE_LOAD * len;
    let mut panels = Vec::new();
    let mut range_table = String::from(
        "Slope of the fitted line against the upper end of the fitted line-load range \
         (the model uses 10 N/m; eq 4 is not linear, so k depends on the range):\n\n\
         | pair | k at 1 N/m (N/m) | k at 10 N/m (N/m) | k at 100 N/m (N/m) | change per decade |\n\
         |---|---:|---:|---:|---:|\n",
    );
    for c in &CURVES {
        let (re, es) = c.crate_params();
        // the crate's fit (the function the model's closed form is checked against) and the
        // closed form the simulation uses
        let (_, r2) = line_stiffness_fit(len, re, es, DEFAULT_MAX_LINE_LOAD);
        let k_used = line_stiffness(len, re, es, DEFAULT_MAX_LINE_LOAD);
        rep.push(
            Row::new(
                format!(
                    "{}: R² of the line through the origin, 0-{} N",
                    c.name,
                    num(p_max)
                ),
                r2,
                0.99,
                Check::AtLeast,
            )
            .src("paper: \"P is proportional to δ\" (Figs 4, 5)"),
        );
        // hand computation: secant P/δ of eq 4 at the middle of the range
        let p_mid = 0.5 * p_max;
        let secant = p_mid / c.delta(p_mid, len);
        rep.push(
            Row::new(
                format!("{}: k used by the model (N/m) vs mid-range secant", c.name),
                k_used,
                secant,
                Check::Rel(0.03),
            )
            .src("P/δ of eq 4/13 at P = 5 N/m × L, by hand"),
        );
        let (k_hand, r2_hand) = c.hand_fit(DEFAULT_MAX_LINE_LOAD);
        rep.push(
            Row::new(
                format!(
                    "{}: k used by the model (N/m) vs hand least squares",
                    c.name
                ),
                k_used,
                k_hand,
                Check::Rel(1e-9),
            )
            .src("eq 4/13 typed from the paper, LSQ over 200 loads"),
        );
        rep.push(
            Row::new(
                format!("{}: R² of the crate's fit vs hand R²", c.name),
                r2,
                r2_hand,
                Check::Abs(1e-12),
            )
            .src("same fit by hand"),
        );
        // largest departure of the line from the curve over the range, as a fraction of P_max
        let mut worst: f64 = 0.0;
        let mut exact_err: f64 = 0.0;
        for i in 1..=400 {
            let p = p_max * i as f64 / 400.0;
            let d = c.delta(p, len);
            worst = worst.max((k_used * d - p).abs() / p_max);
            // the crate's exact law (LineLaw::Exact) inverts the same equation
            exact_err = exact_err.max(rel_err(line_contact_load(d, len, re, es), p));
            // and the crate's eq 4 itself
            exact_err = exact_err.max(rel_err(line_contact_deformation(p, len, re, es), d));
        }
        rep.push(
            Row::report(
                format!(
                    "{}: largest |kδ - P| of the line over the range / P_max",
                    c.name
                ),
                worst,
            )
            .src("eq 4/13 by hand"),
        );
        rep.push(
            Row::new(
                format!("{}: crate's eq 4/13 and its inverse (LineLaw::Exact) vs hand, worst relative error", c.name),
                exact_err,
                1e-9,
                Check::AtMost,
            )
            .src("eq 4/13 typed from the paper"),
        );
        let k1 = c.hand_fit(1.0).0;
        let k100 = c.hand_fit(100.0).0;
        range_table.push_str(&format!(
            "| {} | {} | {} | {} | {:+.1}% |\n",
            c.name,
            num(k1),
            num(k_hand),
            num(k100),
            100.0 * ((k100 / k1).sqrt() - 1.0)
        ));
        // plot: curve from 0 to the range end, and the line
        let curve: Vec<(f64, f64)> = std::iter::once((0.0, 0.0))
            .chain((1..=200).map(|i| {
                let p = p_max * (i as f64 / 200.0).powi(2);
                (c.delta(p, len) * 1e9, p)
            }))
            .collect();
        let d_end = c.delta(p_max, len);
        let line = vec![(0.0, 0.0), (d_end * 1e9, k_used * d_end)];
        panels.push((
            c.name.to_string(),
            vec![
                series("eq 4/13, exact", 0, false, curve),
                series(&format!("line k = {} N/m", num(k_used)), 3, true, line),
            ],
        ));
    }
    rep.notes.push(range_table);
    rep.notes.push(format!(
        "The model's range: line loads up to {} N/m, P up to {} N on L = {} mm; r = {} mm. \
         R² is computed as for a line through the origin, 1 - Σ(P - kδ)²/ΣP².",
        DEFAULT_MAX_LINE_LOAD,
        num(p_max),
        num(len * 1e3),
        num(theory::R * 1e3)
    ));
    rep.panels(
        ctx,
        "fig4_fig5.png",
        "Figs 4 and 5 redrawn: P against δ of eq 4 (rod on the ABS wall) and eq 13 (rod on rod), \
         with the fitted line of the model (dashed).",
        (
            "Line contact: eq 4 / eq 13 (solid) and the fitted spring (dashed), r = 1.98 mm, L = 117.04 mm",
            "approach δ (nm)",
            "force P (N)",
        ),
        &panels,
    );
    rep
}

fn rel_err(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}
