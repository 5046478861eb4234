//! Case 8: the same scenes with the paper's laws and with rapier's own constraint contacts
//! (`RodWorld::use_stock_contacts`, rapier's default 1/60 s step): rebounds of cases 3 and the
//! incline of case 5.

use super::incline::{analytic_acceleration, slide, Lie};
use super::restitution::{impact, Impact, Setup};
use super::{num, CaseReport, Check, Ctx, Row};
use rapier_rods::contact::TangentialModel;

/// Rebound ratio of an impact run with rapier's contacts (30 steps of 1/60 s), and the
/// largest overlap along the line of centres met on the way (m).
fn stock_rebound(setup: Setup, v: f64, e: f64) -> (f64, f64) {
    let mut s = Impact::new(setup, v, e, 0.0);
    s.world.use_stock_contacts();
    let v0 = s.approach();
    let mut max_overlap = f64::NEG_INFINITY;
    for _ in 0..30 {
        s.world.step();
        max_overlap = max_overlap.max(s.overlap());
    }
    (-s.approach() / v0, max_overlap)
}

/// Runs the case.
pub fn run(ctx: &Ctx) -> CaseReport {
    let mut rep = CaseReport::new(
        "stock_vs_paper",
        "The paper's laws against rapier's own contacts: rebounds and the incline",
    );
    let mut table = String::from(
        "| quantity | expected | paper's laws | error | rapier's contacts | error |\n|---|---:|---:|---:|---:|---:|\n",
    );
    let mut line = |rep: &mut CaseReport,
                    q: &str,
                    exp: f64,
                    paper: f64,
                    stock: f64,
                    check: Check,
                    src: &str| {
        rep.push(Row::new(format!("{q}, paper's laws"), paper, exp, check).src(src));
        rep.push(
            Row::new(format!("{q}, rapier's contacts"), stock, exp, check)
                .src(src)
                .info(),
        );
        table.push_str(&format!(
            "| {q} | {} | {} | {:+.2}% | {} | {:+.2}% |\n",
            num(exp),
            num(paper),
            100.0 * (paper / exp - 1.0),
            num(stock),
            100.0 * (stock / exp - 1.0)
        ));
    };
    for (setup, name) in [
        (Setup::CapWall, "cap on wall"),
        (Setup::Parallel, "parallel cylinders"),
    ] {
        let o = impact(setup, 0.5, 0.6);
        let (paper, paper_overlap) = (o.ratio, o.peak_overlap);
        let (stock, stock_overlap) = stock_rebound(setup, 0.5, 0.6);
        line(
            &mut rep,
            &format!("{name}, 0.5 m/s, e = 0.6: rebound ratio"),
            0.6,
            paper,
            stock,
            Check::Rel(0.01),
            "input e",
        );
        rep.push(Row::report(
            format!("{name}: largest overlap along the line of centres, paper's laws (m)"),
            paper_overlap,
        ));
        rep.push(Row::report(
            format!("{name}: largest overlap along the line of centres, rapier's contacts (m)"),
            stock_overlap,
        ));
    }
    let t_end = if ctx.fast { 0.05 } else { 0.2 };
    for (lie, name) in [(Lie::Along, "sliding"), (Lie::Across, "rolling")] {
        let a = analytic_acceleration(lie, 0.3);
        let exp = 0.5 * a * t_end * t_end;
        let paper = slide(lie, 0.3, t_end, false, TangentialModel::Coulomb).1;
        let stock = slide(lie, 0.3, t_end, true, TangentialModel::Coulomb).1;
        line(
            &mut rep,
            &format!("{name} on the 30° chute, μ = 0.3: x at {t_end} s (m)"),
            exp,
            paper,
            stock,
            Check::Rel(0.02),
            if lie == Lie::Along {
                "½ g (sin θ - μ cos θ) t²"
            } else {
                "g sin θ / (1 + I/(m r²)) t²/2"
            },
        );
    }
    rep.notes.push(table);
    rep.notes.push(
        "Rapier's contacts run at its default 1/60 s step with four substeps (length unit one rod \
         diameter), with the pair table's friction and restitution handed to its solver; the \
         paper's laws run at the automatic DEM step. `(pass)`/`(fail)` marks whether rapier's \
         result is within the same tolerance; it does not decide the case. A rebound ratio below \
         zero means the bodies were still closing after 30 steps (0.5 s): they passed into \
         each other (see the largest overlap)."
            .to_string(),
    );
    rep
}
