//! Which axis of a design moves a metric most: for every metric and every axis (a factor with
//! values or scenes, the sample points of the ranges, the repetitions), the standard deviation
//! of the metric over that axis's levels with every other axis held fixed, as the root mean
//! square over all the other axes' combinations. Only combinations where every level ran and
//! gave a value count.

use super::manifest::Collected;
use super::plan::Plan;
use super::SweepError;
use crate::app::output::write_atomic;
use std::collections::BTreeMap;
use std::path::Path;

/// The spread table's file name.
pub const SPREAD: &str = "spread.md";

/// One metric's spread along every axis ([`Plan::groups`]): `None` where no combination was
/// complete or the axis has one level.
#[derive(Clone, Debug, PartialEq)]
pub struct Spread {
    /// The metric.
    pub metric: String,
    /// Per axis: the RMS standard deviation and the number of combinations it is over.
    pub by_axis: Vec<Option<(f64, usize)>>,
}

/// Sample standard deviation (n - 1).
fn sd(values: &[f64]) -> f64 {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
}

/// The spread of metric `k` along axis `g`.
fn along(plan: &Plan, collected: &Collected, k: usize, g: usize) -> Option<(f64, usize)> {
    let levels = plan.variants.iter().map(|v| v.cell[g]).max()? + 1;
    if levels < 2 {
        return None;
    }
    let mut sets: BTreeMap<Vec<usize>, Vec<Option<f64>>> = BTreeMap::new();
    for (v, row) in plan.variants.iter().zip(&collected.rows) {
        let mut key = v.cell.clone();
        key.remove(g);
        let value = if row.status == "done" {
            row.metrics[k]
        } else {
            None
        };
        sets.entry(key).or_default().push(value);
    }
    let complete: Vec<f64> = sets
        .values()
        .filter(|vals| vals.len() == levels && vals.iter().all(Option::is_some))
        .map(|vals| sd(&vals.iter().flatten().copied().collect::<Vec<_>>()))
        .collect();
    if complete.is_empty() {
        return None;
    }
    let rms = (complete.iter().map(|s| s * s).sum::<f64>() / complete.len() as f64).sqrt();
    Some((rms, complete.len()))
}

/// Every metric's spread along every axis of the design.
pub fn spread(plan: &Plan, collected: &Collected) -> Vec<Spread> {
    (plan.def.metrics.iter().enumerate())
        .map(|(k, m)| Spread {
            metric: m.name.clone(),
            by_axis: (0..plan.groups.len())
                .map(|g| along(plan, collected, k, g))
                .collect(),
        })
        .collect()
}

/// The spread table as markdown.
pub fn table(plan: &Plan, spreads: &[Spread]) -> String {
    let mut s = String::from(
        "Standard deviation of each metric along each axis of the design, every other axis \
         held fixed (root mean square over the other axes' combinations; in brackets, how \
         many combinations). Units are the metric's.\n\n| metric |",
    );
    for g in &plan.groups {
        s.push_str(&format!(" sd over {g} |"));
    }
    s.push_str("\n|---|");
    s.push_str(&"---:|".repeat(plan.groups.len()));
    s.push('\n');
    for sp in spreads {
        s.push_str(&format!("| {} |", sp.metric));
        for a in &sp.by_axis {
            match a {
                Some((v, n)) => s.push_str(&format!(" {v:.4e} ({n}) |")),
                None => s.push_str(" - |"),
            }
        }
        s.push('\n');
    }
    s
}

/// Writes `spread.md` into the sweep folder.
pub fn write(plan: &Plan, collected: &Collected, dir: &Path) -> Result<(), SweepError> {
    let text = table(plan, &spread(plan, collected));
    write_atomic(&dir.join(SPREAD), |w| w.write_all(text.as_bytes())).map_err(SweepError::from)
}
