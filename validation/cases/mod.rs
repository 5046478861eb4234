//! The validation cases of rapier-rods (issue 4). Each case is a function
//! `run(&Ctx) -> CaseReport`, whose rows are (quantity, measured, expected, tolerance, pass).
//!
//! Shared by `validation/run.rs` (the `validate` example, full report with plots) and by
//! `tests/validation_fast.rs` (the fast subset inside `cargo test --release`).
//!
//! The expected values are computed here, independently of the crate's own stiffness and
//! damping functions wherever that is possible (see [`theory`]): the laws typed again from the
//! paper, Hertz impact theory, rigid-body impulse solutions, closed-form kinematics.
#![allow(dead_code)]

pub mod bulk_hopper;
pub mod bulk_packing;
pub mod bulk_shear;
pub mod chung_ooi;
pub mod convergence;
pub mod energy_balance;
pub mod energy_switches;
pub mod fig4_fig5;
pub mod fig6;
pub mod force_map;
pub mod incline;
pub mod restitution;
pub mod rotation;
pub mod stock_vs_paper;
pub mod tangential;
pub mod theory;

use rapier_rods::app::output::{palette, plot_lines, plot_panels, Series};
use std::path::{Path, PathBuf};

/// How a case is run.
#[derive(Clone, Debug)]
pub struct Ctx {
    /// The fast subset (small sizes, few parameters), as in `cargo test`.
    pub fast: bool,
    /// Folder for the PNG plots; `None`: no plots.
    pub out: Option<PathBuf>,
}

impl Ctx {
    /// The fast checks without plots (the test).
    pub fn fast_no_plots() -> Self {
        Ctx {
            fast: true,
            out: None,
        }
    }

    /// Path of a plot file, if plots are wanted.
    pub fn plot_path(&self, file: &str) -> Option<PathBuf> {
        self.out.as_ref().map(|d| d.join(file))
    }
}

/// How a row is judged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Check {
    /// |measured - expected| <= tol * |expected|.
    Rel(f64),
    /// |measured - expected| <= tol.
    Abs(f64),
    /// measured <= expected.
    AtMost,
    /// measured >= expected.
    AtLeast,
    /// measured < expected (strict).
    Below,
    /// Reported only: no pass or fail.
    Report,
}

/// One row of a case's table.
#[derive(Clone, Debug)]
pub struct Row {
    /// What is measured, with its unit in brackets.
    pub quantity: String,
    /// The measured value.
    pub measured: f64,
    /// The expected value (or the bound).
    pub expected: f64,
    /// The judgement.
    pub check: Check,
    /// Where the expected value comes from (short).
    pub source: String,
    /// Whether the row decides the case's PASS/FAIL (false: shown for information, e.g. the
    /// stock-rapier column of the comparison, judged with the same tolerance but not gating).
    pub gate: bool,
}

impl Row {
    /// A gating row.
    pub fn new(quantity: impl Into<String>, measured: f64, expected: f64, check: Check) -> Self {
        Row {
            quantity: quantity.into(),
            measured,
            expected,
            check,
            source: String::new(),
            gate: !matches!(check, Check::Report),
        }
    }

    /// A report-only row (no expected value: shown as "-").
    pub fn report(quantity: impl Into<String>, measured: f64) -> Self {
        Row::new(quantity, measured, f64::NAN, Check::Report)
    }

    /// Sets the source.
    pub fn src(mut self, source: impl Into<String>) -> Self {
        self.source = source.into();
        self
    }

    /// Judged but not gating.
    pub fn info(mut self) -> Self {
        self.gate = false;
        self
    }

    /// Whether the measured value meets the check; `None` for report rows.
    pub fn pass(&self) -> Option<bool> {
        let (m, e) = (self.measured, self.expected);
        if !m.is_finite() && !matches!(self.check, Check::Report) {
            return Some(false);
        }
        match self.check {
            Check::Rel(t) => Some((m - e).abs() <= t * e.abs()),
            Check::Abs(t) => Some((m - e).abs() <= t),
            Check::AtMost => Some(m <= e),
            Check::AtLeast => Some(m >= e),
            Check::Below => Some(m < e),
            Check::Report => None,
        }
    }

    /// Status text: PASS, FAIL, report, or (pass)/(fail) for non-gating rows.
    pub fn status(&self) -> &'static str {
        match (self.pass(), self.gate) {
            (None, _) => "report",
            (Some(true), true) => "PASS",
            (Some(false), true) => "FAIL",
            (Some(true), false) => "(pass)",
            (Some(false), false) => "(fail)",
        }
    }

    /// Expected value as text, with the comparison for bounds.
    pub fn expected_text(&self) -> String {
        match self.check {
            Check::Report if self.expected.is_finite() => num(self.expected),
            Check::Report => "-".into(),
            Check::AtMost => format!("≤ {}", num(self.expected)),
            Check::AtLeast => format!("≥ {}", num(self.expected)),
            Check::Below => format!("< {}", num(self.expected)),
            _ => num(self.expected),
        }
    }

    /// Tolerance as text.
    pub fn tolerance_text(&self) -> String {
        match self.check {
            Check::Rel(t) if t < 1e-4 => format!("±{t:e} rel."),
            Check::Rel(t) => format!("±{}%", num(t * 100.0)),
            Check::Abs(t) => format!("±{}", num(t)),
            Check::AtMost | Check::AtLeast | Check::Below => "bound".into(),
            Check::Report => "-".into(),
        }
    }

    /// The relative deviation from the expected value, as text (empty for bounds and reports).
    pub fn deviation_text(&self) -> String {
        match self.check {
            Check::Rel(_) | Check::Abs(_) | Check::Report
                if self.expected != 0.0 && self.expected.is_finite() =>
            {
                format!("{:+.3}%", 100.0 * (self.measured / self.expected - 1.0))
            }
            _ => String::new(),
        }
    }
}

/// A case's outcome.
#[derive(Clone, Debug, Default)]
pub struct CaseReport {
    /// Case name (folder name).
    pub name: String,
    /// One-line title.
    pub title: String,
    /// The rows.
    pub rows: Vec<Row>,
    /// Plot files written (file name in the report folder, caption).
    pub plots: Vec<(String, String)>,
    /// Extra markdown (tables, remarks), in order.
    pub notes: Vec<String>,
    /// Wall-clock time (s).
    pub seconds: f64,
    /// Errors met while running (a plot that could not be written, a scene that did not build).
    pub errors: Vec<String>,
}

impl CaseReport {
    /// An empty report.
    pub fn new(name: &str, title: &str) -> Self {
        CaseReport {
            name: name.into(),
            title: title.into(),
            ..Default::default()
        }
    }

    /// Adds a row.
    pub fn push(&mut self, row: Row) {
        self.rows.push(row);
    }

    /// Whether every gating row passes and nothing went wrong.
    pub fn passed(&self) -> bool {
        self.errors.is_empty() && self.failures().is_empty()
    }

    /// The gating rows that fail.
    pub fn failures(&self) -> Vec<&Row> {
        self.rows
            .iter()
            .filter(|r| r.gate && r.pass() == Some(false))
            .collect()
    }

    /// Records an error unless the case judged at least `expected` gating rows: for the cases
    /// that judge committed results, whose rows are built only from the groups a file holds,
    /// so that a truncated or regenerated file cannot pass by judging less.
    pub fn require_gating_rows(&mut self, expected: usize, source: &str) {
        let judged = self.counts().1;
        if judged < expected {
            self.errors.push(format!(
                "{source}: {judged} gating rows judged, the case judges {expected} (a group of runs is missing)"
            ));
        }
    }

    /// Counts (gating rows passed, gating rows judged).
    pub fn counts(&self) -> (usize, usize) {
        let judged: Vec<_> = self
            .rows
            .iter()
            .filter(|r| r.gate && r.pass().is_some())
            .collect();
        (
            judged.iter().filter(|r| r.pass() == Some(true)).count(),
            judged.len(),
        )
    }

    /// Writes a line plot if plots are wanted; records the file or the error.
    pub fn plot(
        &mut self,
        ctx: &Ctx,
        file: &str,
        caption: &str,
        (title, x, y): (&str, &str, &str),
        series: &[Series],
    ) {
        if let Some(path) = ctx.plot_path(file) {
            match plot_lines(&path, title, x, y, series) {
                Ok(()) => self.plots.push((file.into(), caption.into())),
                Err(e) => self.errors.push(format!("plot {file}: {e}")),
            }
        }
    }

    /// Writes a panel plot if plots are wanted; records the file or the error.
    pub fn panels(
        &mut self,
        ctx: &Ctx,
        file: &str,
        caption: &str,
        (title, x, y): (&str, &str, &str),
        panels: &[(String, Vec<Series>)],
    ) {
        if let Some(path) = ctx.plot_path(file) {
            match plot_panels(&path, title, x, y, panels) {
                Ok(()) => self.plots.push((file.into(), caption.into())),
                Err(e) => self.errors.push(format!("plot {file}: {e}")),
            }
        }
    }

    /// The rows as a markdown table.
    pub fn markdown_table(&self) -> String {
        let mut s = String::from(
            "| quantity | measured | expected | deviation | tolerance | status | source |\n\
             |---|---:|---:|---:|---:|:---:|---|\n",
        );
        let cell = |t: &str| t.replace('|', "\\|");
        for r in &self.rows {
            s.push_str(&format!(
                "| {} | {} | {} | {} | {} | {} | {} |\n",
                cell(&r.quantity),
                num(r.measured),
                r.expected_text(),
                r.deviation_text(),
                r.tolerance_text(),
                r.status(),
                cell(&r.source)
            ));
        }
        s
    }

    /// The rows as plain text for the terminal.
    pub fn text_table(&self) -> String {
        let mut s = String::new();
        for r in &self.rows {
            s.push_str(&format!(
                "  {:<7} {:<62} measured {:>13}  expected {:>13}  tol {:>8}  {}\n",
                r.status(),
                r.quantity,
                num(r.measured),
                r.expected_text(),
                r.tolerance_text(),
                r.deviation_text()
            ));
        }
        for e in &self.errors {
            s.push_str(&format!("  ERROR   {e}\n"));
        }
        s
    }
}

/// A number in 5 significant digits: plain in the usual range, else exponent form.
pub fn num(x: f64) -> String {
    if x.is_nan() {
        return "NaN".into();
    }
    if x == 0.0 {
        return "0".into();
    }
    if !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if (1e-3..1e5).contains(&a) {
        let digits = (4 - a.log10().floor() as i32).clamp(0, 8) as usize;
        let s = format!("{x:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{x:.4e}")
    }
}

/// A series of points.
pub fn series(label: &str, k: usize, dashed: bool, points: Vec<(f64, f64)>) -> Series {
    Series {
        label: label.into(),
        points,
        color: palette(k),
        dashed,
    }
}

/// Relative difference |a - b| / |b|.
pub fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// The crate's root folder (for scenes/ and validation/).
pub fn crate_root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A small deterministic random generator (SplitMix64).
pub struct Rng(u64);

impl Rng {
    /// Seeded generator.
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }

    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [a, b).
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.uniform()
    }

    /// A uniformly distributed unit vector.
    pub fn unit(&mut self) -> [f64; 3] {
        let z = self.range(-1.0, 1.0);
        let phi = self.range(0.0, std::f64::consts::TAU);
        let s = (1.0 - z * z).sqrt();
        [s * phi.cos(), s * phi.sin(), z]
    }
}

/// Peak of sampled data refined by a parabola through the largest sample and its
/// neighbours (equally spaced samples): returns the interpolated maximum.
pub fn parabolic_peak(values: &[f64]) -> f64 {
    let Some((i, &y0)) = values.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)) else {
        return f64::NAN;
    };
    if i == 0 || i + 1 >= values.len() {
        return y0;
    }
    let (ym, yp) = (values[i - 1], values[i + 1]);
    let denom = ym - 2.0 * y0 + yp;
    if denom >= 0.0 {
        return y0;
    }
    let p = 0.5 * (ym - yp) / denom;
    y0 - 0.25 * (ym - yp) * p
}

/// Time at which `y` crosses zero between samples (t0, y0) and (t1, y1) (linear).
pub fn zero_crossing(t0: f64, y0: f64, t1: f64, y1: f64) -> f64 {
    if y1 == y0 {
        return t1;
    }
    t0 + (t1 - t0) * (0.0 - y0) / (y1 - y0)
}

/// The trace of one impact, step by step: the sampled force (for plots), the overlap and force
/// while in contact (for their peaks), and the entry and exit times (overlap zero crossings).
pub struct ImpactTrace {
    dt: f64,
    last: (f64, f64),
    touched: bool,
    t_in: f64,
    t_out: f64,
    overlaps: Vec<f64>,
    forces: Vec<f64>,
    /// `(time, total normal force)` per step, starting from `(0, 0)`.
    pub samples: Vec<(f64, f64)>,
}

impl ImpactTrace {
    /// A trace for steps of `dt` (s) starting at time `t0` with overlap `d0` (m).
    pub fn new(dt: f64, t0: f64, d0: f64) -> Self {
        ImpactTrace {
            dt,
            last: (t0, d0),
            touched: false,
            t_in: f64::NAN,
            t_out: f64::NAN,
            overlaps: Vec::new(),
            forces: Vec::new(),
            samples: vec![(0.0, 0.0)],
        }
    }

    /// Records the step that ended at `t` with overlap `d` and total normal force `f`;
    /// returns true once the bodies are apart again and no contact is left.
    pub fn record(&mut self, t: f64, d: f64, f: f64, no_contact: bool) -> bool {
        let last = self.last;
        // the forces of this step were computed from the positions at its start
        self.samples.push((t - self.dt, f));
        if d > 0.0 || last.1 > 0.0 {
            self.overlaps.push(d.max(0.0));
            self.forces.push(f);
        }
        if last.1 <= 0.0 && d > 0.0 {
            self.t_in = zero_crossing(last.0, last.1, t, d);
            self.touched = true;
        }
        if self.touched && last.1 > 0.0 && d <= 0.0 {
            self.t_out = zero_crossing(last.0, last.1, t, d);
        }
        self.last = (t, d);
        self.touched && no_contact && d < 0.0
    }

    /// A step after the contact, force zero, for the plot's tail.
    pub fn record_after(&mut self, t: f64) {
        self.samples.push((t - self.dt, 0.0));
    }

    /// Contact duration (s), from the overlap's zero crossings.
    pub fn duration(&self) -> f64 {
        self.t_out - self.t_in
    }

    /// Peak overlap (m), parabola through the largest sample.
    pub fn peak_overlap(&self) -> f64 {
        parabolic_peak(&self.overlaps)
    }

    /// Peak normal force (N), parabola through the largest sample.
    pub fn peak_force(&self) -> f64 {
        parabolic_peak(&self.forces)
    }
}

/// Every case, in the report's order: (name, function).
pub type CaseFn = fn(&Ctx) -> CaseReport;

/// The cases in order.
pub fn all() -> Vec<(&'static str, CaseFn)> {
    vec![
        ("fig4_fig5", fig4_fig5::run as CaseFn),
        ("fig6", fig6::run),
        ("force_map", force_map::run),
        ("restitution", restitution::run),
        ("chung_ooi", chung_ooi::run),
        ("tangential", tangential::run),
        ("incline", incline::run),
        ("energy_switches", energy_switches::run),
        ("rotation", rotation::run),
        ("stock_vs_paper", stock_vs_paper::run),
        ("convergence", convergence::run),
        ("energy_balance", energy_balance::run),
        ("bulk_packing", bulk_packing::run),
        ("bulk_hopper", bulk_hopper::run),
        ("bulk_shear", bulk_shear::run),
    ]
}

/// Runs one case, timing it.
pub fn run_timed(f: CaseFn, ctx: &Ctx) -> CaseReport {
    let t0 = std::time::Instant::now();
    let mut r = f(ctx);
    r.seconds = t0.elapsed().as_secs_f64();
    r
}

/// A results table committed by a long run (`validation/bulk_*/results.csv`): a header line,
/// then one line a row; lines starting with `#` are remarks.
pub struct Table {
    /// Column names.
    pub header: Vec<String>,
    /// The rows, as text.
    pub rows: Vec<Vec<String>>,
    /// The `#` lines, without the `#`.
    pub remarks: Vec<String>,
}

impl Table {
    /// Reads `path`; the error names the file.
    pub fn read(path: &Path) -> Result<Table, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut remarks = Vec::new();
        let mut lines = text.lines().filter(|l| {
            if let Some(r) = l.strip_prefix('#') {
                remarks.push(r.trim().to_string());
                false
            } else {
                !l.trim().is_empty()
            }
        });
        let header: Vec<String> = lines
            .next()
            .ok_or_else(|| format!("{}: empty", path.display()))?
            .split(',')
            .map(str::to_string)
            .collect();
        let rows: Vec<Vec<String>> = lines
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect();
        Ok(Table {
            header,
            rows,
            remarks,
        })
    }

    /// The number in column `name` of row `i` (NaN if absent or not a number).
    pub fn num(&self, i: usize, name: &str) -> f64 {
        self.header
            .iter()
            .position(|h| h == name)
            .and_then(|c| self.rows[i].get(c))
            .and_then(|t| t.parse().ok())
            .unwrap_or(f64::NAN)
    }

    /// The text in column `name` of row `i`.
    pub fn text(&self, i: usize, name: &str) -> &str {
        self.header
            .iter()
            .position(|h| h == name)
            .and_then(|c| self.rows[i].get(c))
            .map(String::as_str)
            .unwrap_or("")
    }
}

pub use rapier_rods::app::measure::mean_sd;

/// Blocks a long run's window is cut into to estimate, from the run alone, how much a rerun
/// would scatter (the silo's rate, the drum's θ).
pub const BLOCKS: usize = 5;

/// The standard error of the mean of one value per block: their sd over √(number of blocks),
/// what an independent rerun would scatter by if the blocks are independent.
pub fn block_standard_error(blocks: &[f64]) -> f64 {
    mean_sd(blocks).1 / (blocks.len() as f64).sqrt()
}
