//! Bulk case 1 (issue 10): random packings of rods poured into a box, against aspect ratio.
//! Reads the committed results of the long run (`validation/bulk_packing/results.csv`, made by
//! `target/release/examples/bulk packing`, see `docs/bulk.md`); computes nothing itself but the
//! references.

use super::{crate_root, mean_sd, num, series, CaseReport, Check, Ctx, Row, Table};
use std::f64::consts::PI;

/// The frictionless jammed packing of spherocylinders against L/D: spheres at random close
/// packing 0.64 (Scott & Kilgour 1969; Williams & Philipse 2003, PRE 67, 051301), the maximum
/// 0.721 ± 0.001 at L/D = 0.45 (Imaz González et al. 2023, J. Phys. Chem. B 127, 6814), and at
/// L/D = 1 and 2 the values of that curve as read off its figure (about ±0.01).
pub const FRICTIONLESS_REFERENCE: [(f64, f64); 4] =
    [(0.0, 0.64), (0.5, 0.72), (1.0, 0.70), (2.0, 0.67)];

/// Tolerance on the volume fraction at L/D <= 2 (issue 10).
pub const PHI_TOLERANCE: f64 = 0.02;

/// The random contact equation (Philipse 1996, Langmuir 12, 1127) for spherocylinders of
/// diameter 1 and cylinder length `aspect`: φ = <C> V_p / V_ex, with the particle volume
/// V_p = π/4 α + π/6 and the orientation-averaged excluded volume
/// V_ex = 4π/3 + 2π α + 2 α² <|sin γ|> (Onsager), γ the angle between two rods' axes:
/// <|sin γ|> = π/4 for isotropic axes, where for α ≫ 1 it is φ α = <C>/2.
pub fn random_contact_fraction(aspect: f64, contacts: f64, mean_sin_gamma: f64) -> f64 {
    let vp = PI / 4.0 * aspect + PI / 6.0;
    let vex = 4.0 * PI / 3.0 + 2.0 * PI * aspect + 2.0 * aspect * aspect * mean_sin_gamma;
    contacts * vp / vex
}

/// <|sin γ|> of isotropic axes.
pub const ISOTROPIC_SIN: f64 = PI / 4.0;

/// One group of runs (same L/D, friction and modulus): (φ mean, φ sd, Z mean, runs,
/// <|sin γ|> mean).
fn group(
    t: &Table,
    aspect: f64,
    friction: f64,
    factor: f64,
) -> Option<(f64, f64, f64, usize, f64)> {
    let idx: Vec<usize> = (0..t.rows.len())
        .filter(|&i| {
            t.num(i, "aspect") == aspect
                && t.num(i, "friction") == friction
                && t.num(i, "modulus_factor") == factor
        })
        .collect();
    if idx.is_empty() {
        return None;
    }
    let phis: Vec<f64> = idx.iter().map(|&i| t.num(i, "volume_fraction")).collect();
    let zs: Vec<f64> = idx.iter().map(|&i| t.num(i, "coordination")).collect();
    let sins: Vec<f64> = idx.iter().map(|&i| t.num(i, "mean_sin_gamma")).collect();
    let (m, sd) = mean_sd(&phis);
    Some((m, sd, mean_sd(&zs).0, idx.len(), mean_sd(&sins).0))
}

const ASPECTS: [f64; 6] = [0.0, 0.5, 1.0, 2.0, 4.0, 8.0];

/// The gating rows the case judges when every group of runs is there.
const GATING_ROWS: usize = 8;

/// Runs the case.
pub fn run(ctx: &Ctx) -> CaseReport {
    let mut rep = CaseReport::new(
        "bulk_packing",
        "Random packing of poured rods against L/D (frictionless and μ = 0.5), committed long run",
    );
    let path = crate_root().join("validation/bulk_packing/results.csv");
    let t = match Table::read(&path) {
        Ok(t) => t,
        Err(e) => {
            rep.errors.push(e);
            return rep;
        }
    };
    let mut table = String::from(
        "| L/D | μ | E factor | runs | φ core (mean ± sd) | Z (mean) | <\\|sin γ\\|> | reference φ | random contact φ from Z, measured <\\|sin γ\\|> | the same, isotropic |\n|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    let mut ours = Vec::new();
    let mut spread = Vec::new();
    let mut friction_curve = Vec::new();
    for (friction, factor) in [(0.0, 1.0), (0.0, 0.5), (0.0, 2.0), (0.0, 4.0), (0.5, 1.0)] {
        for aspect in ASPECTS {
            let Some((m, sd, z, n, sin)) = group(&t, aspect, friction, factor) else {
                continue;
            };
            let reference = FRICTIONLESS_REFERENCE
                .iter()
                .find(|r| r.0 == aspect)
                .map(|r| r.1);
            let rce = random_contact_fraction(aspect, z, sin);
            let rce_iso = random_contact_fraction(aspect, z, ISOTROPIC_SIN);
            table.push_str(&format!(
                "| {aspect} | {friction} | {factor} | {n} | {} ± {} | {} | {} | {} | {} | {} |\n",
                num(m),
                num(sd),
                num(z),
                num(sin),
                reference.map(num).unwrap_or_else(|| "-".into()),
                // the equation is for long rods: shown from L/D = 4 on
                if aspect >= 4.0 { num(rce) } else { "-".into() },
                if aspect >= 4.0 {
                    num(rce_iso)
                } else {
                    "-".into()
                }
            ));
            if friction == 0.0 && factor == 1.0 {
                ours.push((aspect, m));
                spread.push((aspect, m - sd, m + sd));
                if let Some(r) = reference {
                    rep.push(
                        Row::new(
                            format!("L/D = {aspect}, μ = 0: core volume fraction ({n} runs)"),
                            m,
                            r,
                            Check::Abs(PHI_TOLERANCE),
                        )
                        .src("frictionless jammed spherocylinders (Williams & Philipse 2003; Imaz González et al. 2023)"),
                    );
                }
                if aspect == 8.0 {
                    rep.push(
                        Row::new(
                            format!(
                                "L/D = 8, μ = 0: φ against the random contact equation, our Z = {} and <|sin γ|> = {}",
                                num(z),
                                num(sin)
                            ),
                            m,
                            rce,
                            Check::Rel(0.10),
                        )
                        .src("φ = <C> V_p / V_ex (Philipse 1996), ±10% (issue 10)"),
                    );
                    rep.push(
                        Row::new(
                            "L/D = 8, μ = 0: the same with isotropic axes (<|sin γ|> = π/4)",
                            m,
                            rce_iso,
                            Check::Rel(0.10),
                        )
                        .src("Philipse 1996 as usually quoted")
                        .info(),
                    );
                }
                if aspect == 4.0 {
                    rep.push(
                        Row::new(
                            "L/D = 4, μ = 0: φ against the random contact equation with our Z and <|sin γ|>",
                            m,
                            rce,
                            Check::Report,
                        )
                        .src("Philipse 1996 (not gating: L/D = 4 is short for it)"),
                    );
                }
            }
            if friction == 0.5 && factor == 1.0 {
                friction_curve.push((aspect, m));
                if let Some((m0, ..)) = group(&t, aspect, 0.0, 1.0) {
                    rep.push(
                        Row::new(
                            format!("L/D = {aspect}: φ at μ = 0.5 below φ at μ = 0"),
                            m,
                            m0,
                            Check::Below,
                        )
                        .src("friction lowers random packings (issue 10)"),
                    );
                }
            }
        }
    }
    // the core's top against the bed's settled surface (the scene's core is sized in advance)
    for aspect in [4.0, 8.0] {
        let below: Vec<f64> = (0..t.rows.len())
            .filter(|&i| {
                t.num(i, "aspect") == aspect
                    && t.num(i, "friction") == 0.0
                    && t.num(i, "modulus_factor") == 1.0
            })
            .map(|i| t.num(i, "volume_fraction_below_surface"))
            .collect();
        if !below.is_empty() {
            rep.push(
                Row::report(
                    format!("L/D = {aspect}, μ = 0: φ with the core's top L/2 + r + D below the settled surface"),
                    mean_sd(&below).0,
                )
                .src("check of the core: the scene's core is sized on the reference fraction"),
            );
        }
    }
    // the modulus: halving and doubling E at L/D = 2 against the seeds' spread
    if let Some((m1, sd1, _, n1, _)) = group(&t, 2.0, 0.0, 1.0) {
        for factor in [0.5, 2.0] {
            if let Some((m, _, _, n, _)) = group(&t, 2.0, 0.0, factor) {
                rep.push(
                    Row::new(
                        format!("L/D = 2: |φ(E × {factor}) - φ(E)| ({n} and {n1} runs) within the seeds' spread"),
                        (m - m1).abs(),
                        sd1.max(1e-4),
                        Check::AtMost,
                    )
                    .src("issue 10: the reduced modulus must not move the result beyond its run-to-run spread"),
                );
            }
        }
        if let Some((m, _, _, n, _)) = group(&t, 2.0, 0.0, 4.0) {
            rep.push(
                Row::report(
                    format!("L/D = 2: φ(E × 4) - φ(E) ({n} run), towards the hard limit"),
                    m - m1,
                )
                .src("softer contacts overlap more: φ falls as E grows"),
            );
        }
    }
    let remarks: Vec<String> = t.remarks.clone();
    let wall: f64 = (0..t.rows.len())
        .map(|i| t.num(i, "wall_s"))
        .filter(|w| w.is_finite())
        .sum();
    rep.notes.push(format!(
        "Core: at least L/2 + r + D from the side walls and the floor and from the top of the bed at the reference \
         fraction plus 0.06. {} runs, {} s of wall time in all on 2 shared cores.\n\n{table}{}",
        t.rows.len(),
        num(wall),
        remarks.join("\n")
    ));
    let refs: Vec<(f64, f64)> = FRICTIONLESS_REFERENCE.to_vec();
    let mut lines = vec![series("ours, μ = 0 (mean of the seeds)", 0, false, ours)];
    lines.push(series(
        "ours, μ = 0, mean - sd",
        0,
        true,
        spread.iter().map(|s| (s.0, s.1)).collect(),
    ));
    lines.push(series(
        "ours, μ = 0, mean + sd",
        0,
        true,
        spread.iter().map(|s| (s.0, s.2)).collect(),
    ));
    lines.push(series("frictionless jammed reference", 1, false, refs));
    if friction_curve.len() > 1 {
        lines.push(series("ours, μ = 0.5", 2, false, friction_curve));
    }
    let rce: Vec<(f64, f64)> = ASPECTS
        .iter()
        .filter(|&&a| a >= 4.0)
        .filter_map(|&a| group(&t, a, 0.0, 1.0).map(|g| (a, random_contact_fraction(a, g.2, g.4))))
        .collect();
    if rce.len() > 1 {
        lines.push(series("random contact equation with our Z", 3, true, rce));
    }
    rep.plot(
        ctx,
        "bulk_packing_phi.png",
        "Core volume fraction against L/D: ours (three seeds, mean and ± sd), the frictionless jammed curve, the random contact equation",
        ("Random packing of poured spherocylinders", "L/D", "volume fraction φ"),
        &lines,
    );
    // the four frictionless fractions with a reference (L/D 0 to 2), the random contact
    // equation at L/D = 8, friction at L/D = 2 and the two moduli
    rep.require_gating_rows(GATING_ROWS, "validation/bulk_packing/results.csv");
    rep
}
