//! PNG plots: line plots (single and side-by-side panels) and top-view snapshots of
//! rods lying on a plane.
//!
//! Text is drawn with the DejaVu Sans font embedded in the binary (crate `dejavu`),
//! registered with plotters as `"sans-serif"` by [`register_fonts`]; every plotting
//! function here calls it, so callers need not.

use std::f64::consts::PI;
use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{write_atomic_png, OutputError};

/// Font family name under which the embedded font is registered.
const FONT: &str = "sans-serif";

/// Registers the embedded DejaVu Sans font (normal and bold) with plotters under the
/// family name `"sans-serif"`. Runs once per process; later calls return the first
/// result. Called by every plotting function of this module; call it yourself only
/// before drawing text with plotters elsewhere.
pub fn register_fonts() -> Result<(), String> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
            .map_err(|_| "embedded font DejaVu Sans could not be loaded".to_string())?;
        plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold())
            .map_err(|_| "embedded font DejaVu Sans Bold could not be loaded".to_string())
    })
    .clone()
}

/// Colour number `i` of a set of 10 distinguishable colours (Tableau 10, with its
/// grey replaced by indigo so that grey stays free for fixed rods), as RGB bytes;
/// repeats after 10.
pub fn palette(i: usize) -> (u8, u8, u8) {
    const COLORS: [(u8, u8, u8); 10] = [
        (31, 119, 180),
        (255, 127, 14),
        (44, 160, 44),
        (214, 39, 40),
        (148, 103, 189),
        (140, 86, 75),
        (227, 119, 194),
        (57, 59, 121),
        (188, 189, 34),
        (23, 190, 207),
    ];
    COLORS[i % COLORS.len()]
}

/// A line on a plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Text of its legend entry; an empty label gives no legend entry.
    pub label: String,
    /// Points (x, y) in the units of the axis labels, joined in the order given.
    pub points: Vec<(f64, f64)>,
    /// Line colour, RGB (see [`palette`]).
    pub color: (u8, u8, u8),
    /// Whether the line is dashed rather than solid.
    pub dashed: bool,
}

/// One rod seen from above, for [`plot_snapshots`]. Lengths in metres.
#[derive(Debug, Clone, PartialEq)]
pub struct RodOutline {
    /// Centre projected on the plane: (x down-slope, y across) (m).
    pub center: [f64; 2],
    /// In-plane components of the rod's unit axis. A flat rod has a unit vector
    /// here; for a tilted rod pass the projection of its 3-D unit axis (length
    /// below 1), which shortens the drawn rod as seen from above.
    pub axis: [f64; 2],
    /// Half of the cylinder length, without the caps (m).
    pub half_length: f64,
    /// Radius of the cylinder and caps (m).
    pub radius: f64,
    /// Fixed rods are drawn grey; free rods in the colour of their index.
    pub fixed: bool,
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;
type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Width of a line-plot image (px).
const LINES_WIDTH: u32 = 1200;
/// Height of line-plot images (px).
const PLOT_HEIGHT: u32 = 800;
/// Width of one panel of [`plot_panels`] (px).
const PANEL_WIDTH: u32 = 600;
/// Most panels in one [`plot_panels`] image.
const MAX_PANELS: usize = 8;
/// Most snapshots in one [`plot_snapshots`] image.
const MAX_SNAPSHOTS: usize = 36;
/// Height of the band holding the title of a whole image (px).
const TITLE_BAND: u32 = 50;
/// Height of the band holding a panel's title (px).
const PANEL_TITLE_BAND: u32 = 36;

fn draw_err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

fn rgb((r, g, b): (u8, u8, u8)) -> RGBColor {
    RGBColor(r, g, b)
}

fn plot_error(path: &Path, message: String) -> OutputError {
    OutputError::Plot {
        path: path.to_path_buf(),
        message,
    }
}

/// Smallest and largest x and y over the series; errors on no points or non-finite
/// values, naming the series (and panel, via `context`).
fn data_bounds(series: &[Series], context: &str) -> Result<[(f64, f64); 2], String> {
    if series.is_empty() {
        return Err(format!("{context}no series to plot"));
    }
    let mut bx = (f64::INFINITY, f64::NEG_INFINITY);
    let mut by = bx;
    for (k, s) in series.iter().enumerate() {
        for (j, &(x, y)) in s.points.iter().enumerate() {
            for (axis, v) in [("x", x), ("y", y)] {
                if !v.is_finite() {
                    return Err(format!(
                        "{context}series {k} ('{}') point {j}: {axis} is {v}",
                        s.label
                    ));
                }
            }
            bx = (bx.0.min(x), bx.1.max(x));
            by = (by.0.min(y), by.1.max(y));
        }
    }
    if bx.0 > bx.1 {
        return Err(format!("{context}all series are empty (no points)"));
    }
    Ok([bx, by])
}

/// Axis range from data bounds with a 5 % margin on each side; a zero-width range
/// is widened around its value.
fn padded((lo, hi): (f64, f64), axis: &str) -> Result<(f64, f64), String> {
    let span = hi - lo;
    // A span below ~1e-12 of the magnitude cannot be resolved in f64 ticks: treat
    // it as a constant.
    let (a, b) = if span > 1e-12 * lo.abs().max(hi.abs()) {
        (lo - 0.05 * span, hi + 0.05 * span)
    } else {
        let pad = if lo != 0.0 { 0.05 * lo.abs() } else { 1.0 };
        (lo - pad, hi + pad)
    };
    if (b - a).is_finite() && b > a {
        Ok((a, b))
    } else {
        Err(format!("{axis} range {lo} .. {hi} is too large to plot"))
    }
}

/// Spacing of the labelled ticks plotters puts on `lo..hi` for at most `n` labels.
fn tick_step(lo: f64, hi: f64, n: usize) -> f64 {
    let points = RangedCoordf64::from(lo..hi).key_points(n);
    match points.as_slice() {
        [a, b, ..] => b - a,
        _ => hi - lo,
    }
}

/// Tick label for value `v` on an axis with labelled ticks every `step`, whose
/// largest absolute value is `magnitude`: as many decimals as the step needs, or
/// exponent notation for very small or large magnitudes.
fn tick_label(v: f64, step: f64, magnitude: f64) -> String {
    let v = if v.abs() < step * 1e-6 { 0.0 } else { v };
    let step_exp = (step.log10() + 1e-9).floor();
    if !(1e-3..1e5).contains(&magnitude) {
        let digits = (magnitude.log10().floor() - step_exp).clamp(0.0, 6.0) as usize;
        format!("{v:.digits$e}")
    } else {
        let decimals = (-step_exp).clamp(0.0, 10.0) as usize;
        format!("{v:.decimals$}")
    }
}

/// Builds a chart with grid and axis labels on `area` for the given ranges.
fn build_chart<'a, 'b>(
    area: &'a Area<'b>,
    x_label: &str,
    y_label: &str,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    layout: &Layout,
) -> Result<Chart<'a, 'b>, String> {
    let mut chart = ChartBuilder::on(area)
        .margin_top(layout.margin_top)
        .margin_bottom(layout.margin_bottom)
        .margin_left(layout.margin_left)
        .margin_right(layout.margin_right)
        .x_label_area_size(layout.x_label_area)
        .y_label_area_size(layout.y_label_area)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(draw_err)?;
    let (xs, ys) = (
        tick_step(x0, x1, layout.x_ticks),
        tick_step(y0, y1, layout.y_ticks),
    );
    let (xm, ym) = (x0.abs().max(x1.abs()), y0.abs().max(y1.abs()));
    let xf = move |v: &f64| tick_label(*v, xs, xm);
    let yf = move |v: &f64| tick_label(*v, ys, ym);
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_labels(layout.x_ticks)
        .y_labels(layout.y_ticks)
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .label_style((FONT, layout.tick_font).into_font().color(&BLACK))
        .axis_desc_style((FONT, layout.desc_font).into_font().color(&BLACK))
        .axis_style(ShapeStyle {
            color: BLACK.to_rgba(),
            filled: false,
            stroke_width: 1,
        })
        .bold_line_style(RGBColor(205, 205, 205))
        .light_line_style(RGBColor(238, 238, 238))
        .max_light_lines(4)
        .draw()
        .map_err(draw_err)?;
    Ok(chart)
}

/// Sizes (px) of the parts of a chart.
struct Layout {
    margin_top: u32,
    margin_bottom: u32,
    margin_left: u32,
    margin_right: u32,
    x_label_area: u32,
    y_label_area: u32,
    x_ticks: usize,
    y_ticks: usize,
    tick_font: u32,
    desc_font: u32,
}

const LINE_LAYOUT: Layout = Layout {
    margin_top: 10,
    margin_bottom: 10,
    margin_left: 10,
    margin_right: 30,
    x_label_area: 65,
    y_label_area: 110,
    x_ticks: 10,
    y_ticks: 10,
    tick_font: 18,
    desc_font: 21,
};

const PANEL_LAYOUT: Layout = Layout {
    x_ticks: 6,
    ..LINE_LAYOUT
};

/// Writes `text` centred in `band` (a strip across the top of an image or panel).
fn draw_band_title(band: &Area<'_>, text: &str, size: u32, bold: bool) -> Result<(), String> {
    let (w, h) = band.dim_in_pixel();
    let font = if bold {
        (FONT, size, FontStyle::Bold).into_font()
    } else {
        (FONT, size).into_font()
    };
    let style = font.color(&BLACK).pos(Pos::new(HPos::Center, VPos::Center));
    band.draw(&Text::new(
        text.to_string(),
        (w as i32 / 2, h as i32 / 2),
        style,
    ))
    .map_err(draw_err)
}

/// Draws the series on a chart: solid or dashed lines 2 px wide, a dot for a
/// series of a single point.
fn draw_series(chart: &mut Chart<'_, '_>, series: &[Series]) -> Result<(), String> {
    for s in series {
        let style = ShapeStyle {
            color: rgb(s.color).to_rgba(),
            filled: false,
            stroke_width: 2,
        };
        if s.points.len() == 1 {
            chart
                .draw_series(std::iter::once(Circle::new(
                    s.points[0],
                    4,
                    rgb(s.color).filled(),
                )))
                .map_err(draw_err)?;
        } else if s.dashed {
            chart
                .draw_series(DashedLineSeries::new(
                    s.points.iter().copied(),
                    10,
                    7,
                    style,
                ))
                .map_err(draw_err)?;
        } else {
            chart
                .draw_series(LineSeries::new(s.points.iter().copied(), style))
                .map_err(draw_err)?;
        }
    }
    Ok(())
}

/// A rectangle in pixels: left, top, right, bottom.
#[derive(Debug, Clone, Copy)]
struct PxRect {
    x0: i32,
    y0: i32,
    x1: i32,
    y1: i32,
}

/// Pixel rectangle of the plotting area that `build_chart` makes on an area of
/// `w`×`h` pixels with `layout`, in the area's own coordinates.
fn plot_rect((w, h): (u32, u32), layout: &Layout) -> PxRect {
    PxRect {
        x0: (layout.margin_left + layout.y_label_area) as i32,
        y0: layout.margin_top as i32,
        x1: w as i32 - layout.margin_right as i32,
        y1: h as i32 - (layout.margin_bottom + layout.x_label_area) as i32,
    }
}

/// Pixel positions (in the frame of `rect`) along every series: the data points and
/// samples every few pixels along each segment, used to find where a legend covers
/// the least.
fn series_pixels(
    series: &[Series],
    rect: PxRect,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Vec<(i32, i32)> {
    let sx = f64::from(rect.x1 - rect.x0) / (x1 - x0);
    let sy = f64::from(rect.y1 - rect.y0) / (y1 - y0);
    let to_px = |&(x, y): &(f64, f64)| {
        (
            f64::from(rect.x0) + (x - x0) * sx,
            f64::from(rect.y1) - (y - y0) * sy,
        )
    };
    let mut out = Vec::new();
    for s in series {
        let mut prev: Option<(f64, f64)> = None;
        for p in &s.points {
            let q = to_px(p);
            if let Some(a) = prev {
                let (dx, dy) = (q.0 - a.0, q.1 - a.1);
                let steps = ((dx.hypot(dy) / 4.0).ceil() as usize).clamp(1, 400);
                for k in 1..steps {
                    let t = k as f64 / steps as f64;
                    out.push(((a.0 + dx * t) as i32, (a.1 + dy * t) as i32));
                }
            }
            out.push((q.0 as i32, q.1 as i32));
            prev = Some(q);
        }
    }
    out
}

const LEGEND_FONT: u32 = 17;
const LEGEND_ROW: i32 = 24;
const LEGEND_SAMPLE: i32 = 36;
const LEGEND_PAD: i32 = 10;
const LEGEND_INSET: i32 = 10;

/// Size and arrangement of a legend box.
struct LegendPlan {
    /// Indices of the series that have a label.
    entries: Vec<usize>,
    rows: i32,
    col_w: i32,
    box_w: i32,
    box_h: i32,
}

/// Plans the legend of `series` for a plotting area `rect`; `None` if no series has
/// a label. Long legends get several columns.
fn legend_plan(series: &[Series], rect: PxRect) -> Result<Option<LegendPlan>, String> {
    let entries: Vec<usize> = (0..series.len())
        .filter(|&k| !series[k].label.is_empty())
        .collect();
    if entries.is_empty() {
        return Ok(None);
    }
    let font = (FONT, LEGEND_FONT).into_font();
    let mut text_w = 0i32;
    for &k in &entries {
        let (w, _) = font.box_size(&series[k].label).map_err(draw_err)?;
        text_w = text_w.max(w as i32);
    }
    let (plot_w, plot_h) = (rect.x1 - rect.x0, rect.y1 - rect.y0);
    let rows_fit = ((plot_h - 2 * LEGEND_INSET - 2 * LEGEND_PAD) / LEGEND_ROW).max(1) as usize;
    let cols = entries.len().div_ceil(rows_fit);
    let rows = entries.len().div_ceil(cols) as i32;
    let col_w = LEGEND_SAMPLE + 8 + text_w + 16;
    let box_w = (cols as i32 * col_w + 2 * LEGEND_PAD - 16).min(plot_w - 2 * LEGEND_INSET);
    let box_h = rows * LEGEND_ROW + 2 * LEGEND_PAD - (LEGEND_ROW - LEGEND_FONT as i32);
    Ok(Some(LegendPlan {
        entries,
        rows,
        col_w,
        box_w,
        box_h,
    }))
}

/// Top-left corner (in the frame of `rect`) of the legend position that covers the
/// fewest data pixels, and that number. Candidates: the four corners of the
/// plotting area and the middles of its top and bottom edges, tried in that order.
fn place_legend(
    plan: &LegendPlan,
    rect: PxRect,
    series: &[Series],
    xr: (f64, f64),
    yr: (f64, f64),
) -> ((i32, i32), usize) {
    let left = rect.x0 + LEGEND_INSET;
    let right = rect.x1 - LEGEND_INSET - plan.box_w;
    let mid = (rect.x0 + rect.x1 - plan.box_w) / 2;
    let top = rect.y0 + LEGEND_INSET;
    let bottom = rect.y1 - LEGEND_INSET - plan.box_h;
    let candidates = [
        (right, top),
        (left, top),
        (right, bottom),
        (left, bottom),
        (mid, top),
        (mid, bottom),
    ];
    let pixels = series_pixels(series, rect, xr, yr);
    let (w, h) = (plan.box_w, plan.box_h);
    let mut best = (candidates[0], usize::MAX);
    for (x0, y0) in candidates {
        let n = pixels
            .iter()
            .filter(|&&(x, y)| x >= x0 - 4 && x <= x0 + w + 4 && y >= y0 - 4 && y <= y0 + h + 4)
            .count();
        if n < best.1 {
            best = ((x0, y0), n);
        }
    }
    best
}

/// Fraction of the plot height to keep free above the data so that the legend
/// covers nothing, if the legend covers data wherever it goes and the headroom
/// stays moderate (at most 40 % of the height).
fn legend_headroom(
    series: &[Series],
    rect: PxRect,
    xr: (f64, f64),
    yr: (f64, f64),
) -> Result<f64, String> {
    let Some(plan) = legend_plan(series, rect)? else {
        return Ok(0.0);
    };
    let (_, covered) = place_legend(&plan, rect, series, xr, yr);
    let f = f64::from(plan.box_h + 2 * LEGEND_INSET + 4) / f64::from(rect.y1 - rect.y0);
    Ok(if covered > 0 && f <= 0.4 { f } else { 0.0 })
}

/// Raises the top of `yr` so that the top fraction `f` of the plot is free of data.
fn with_headroom((y0, y1): (f64, f64), f: f64) -> (f64, f64) {
    if f > 0.0 {
        (y0, y0 + (y1 - y0) / (1.0 - f))
    } else {
        (y0, y1)
    }
}

/// Draws the legend of `series` on `area` (whose plotting area is `rect`, in the
/// area's own coordinates) where it covers the least data.
fn draw_legend(
    area: &Area<'_>,
    rect: PxRect,
    series: &[Series],
    xr: (f64, f64),
    yr: (f64, f64),
) -> Result<(), String> {
    let Some(plan) = legend_plan(series, rect)? else {
        return Ok(());
    };
    let ((x0, y0), _) = place_legend(&plan, rect, series, xr, yr);
    let corners = [(x0, y0), (x0 + plan.box_w, y0 + plan.box_h)];
    area.draw(&Rectangle::new(corners, WHITE.mix(0.9).filled()))
        .map_err(draw_err)?;
    area.draw(&Rectangle::new(
        corners,
        ShapeStyle {
            color: RGBColor(120, 120, 120).to_rgba(),
            filled: false,
            stroke_width: 1,
        },
    ))
    .map_err(draw_err)?;
    let text_style = (FONT, LEGEND_FONT)
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    for (k, &i) in plan.entries.iter().enumerate() {
        let s = &series[i];
        let col = (k as i32) / plan.rows;
        let row = (k as i32) % plan.rows;
        let lx = x0 + LEGEND_PAD + col * plan.col_w;
        let cy = y0 + LEGEND_PAD + row * LEGEND_ROW + LEGEND_FONT as i32 / 2;
        let style = ShapeStyle {
            color: rgb(s.color).to_rgba(),
            filled: false,
            stroke_width: 3,
        };
        let line = vec![(lx, cy), (lx + LEGEND_SAMPLE, cy)];
        if s.dashed {
            area.draw(&DashedPathElement::new(line, 8, 5, style))
                .map_err(draw_err)?;
        } else {
            area.draw(&PathElement::new(line, style))
                .map_err(draw_err)?;
        }
        area.draw(&Text::new(
            s.label.clone(),
            (lx + LEGEND_SAMPLE + 8, cy),
            text_style.clone(),
        ))
        .map_err(draw_err)?;
    }
    Ok(())
}

/// Draws one line chart (grid, series, legend) on `body`, below a title drawn in
/// `band`.
#[allow(clippy::too_many_arguments)]
fn draw_line_panel(
    band: &Area<'_>,
    body: &Area<'_>,
    title: (&str, u32, bool),
    x_label: &str,
    y_label: &str,
    x_range: (f64, f64),
    y_range: (f64, f64),
    series: &[Series],
    layout: &Layout,
) -> Result<(), String> {
    draw_band_title(band, title.0, title.1, title.2)?;
    let mut chart = build_chart(body, x_label, y_label, x_range, y_range, layout)?;
    draw_series(&mut chart, series)?;
    let rect = plot_rect(body.dim_in_pixel(), layout);
    draw_legend(body, rect, series, x_range, y_range)
}

/// Draws a line plot into a 1200×800 PNG at `path`: title, axis labels (put the
/// units in them, e.g. `"time t (s)"`), light grid, one line per series (solid or
/// dashed, 2 px; a lone point as a dot) and a legend box (series with a non-empty
/// label) where it hides the least data. Axis ranges come from the data with a 5 %
/// margin; if the legend would cover data wherever it went, the top of the y range
/// is raised to make room for it.
///
/// Errors (nothing is written): no series, no points at all, or a non-finite
/// coordinate (the message names the series and point).
pub fn plot_lines(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> Result<(), OutputError> {
    let err = |m: String| plot_error(path, m);
    register_fonts().map_err(err)?;
    let [bx, by] = data_bounds(series, "").map_err(err)?;
    let xr = padded(bx, "x").map_err(err)?;
    let yr = padded(by, "y").map_err(err)?;
    let layout = &LINE_LAYOUT;
    let rect = plot_rect((LINES_WIDTH, PLOT_HEIGHT - TITLE_BAND), layout);
    let yr = with_headroom(yr, legend_headroom(series, rect, xr, yr).map_err(err)?);
    write_atomic_png(path, |tmp| {
        let root = BitMapBackend::new(tmp, (LINES_WIDTH, PLOT_HEIGHT)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let (band, body) = root.split_vertically(TITLE_BAND);
        draw_line_panel(
            &band,
            &body,
            (title, 28, true),
            x_label,
            y_label,
            xr,
            yr,
            series,
            layout,
        )?;
        root.present().map_err(draw_err)
    })
}

/// The fonts registered and the panel count checked (at least one, at most
/// [`MAX_PANELS`]) before a panel figure is drawn.
fn prepare_panels(path: &Path, count: usize) -> Result<(), OutputError> {
    let err = |m: String| plot_error(path, m);
    register_fonts().map_err(err)?;
    if count == 0 {
        return Err(err("no panels to plot".to_string()));
    }
    if count > MAX_PANELS {
        return Err(err(format!(
            "{count} panels given, at most {MAX_PANELS} fit in one image"
        )));
    }
    Ok(())
}

/// Draws several line plots side by side into one PNG at `path` (600 px wide per
/// panel, 800 px high): the overall `title` on top, then one panel per entry of
/// `panels` (its own title and series), all panels sharing the y range (and
/// `y_label`, written on the first), each with the x range of its own data. Ranges
/// have a 5 % margin (and headroom for legends, as in [`plot_lines`]). At most 8
/// panels.
///
/// Errors (nothing is written): no panels, too many, a panel without points, or a
/// non-finite coordinate (the message names the panel, series and point).
pub fn plot_panels(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    panels: &[(String, Vec<Series>)],
) -> Result<(), OutputError> {
    let err = |m: String| plot_error(path, m);
    prepare_panels(path, panels.len())?;
    let mut x_ranges = Vec::with_capacity(panels.len());
    let mut by = (f64::INFINITY, f64::NEG_INFINITY);
    for (k, (name, series)) in panels.iter().enumerate() {
        let [bx, b] = data_bounds(series, &format!("panel {k} ('{name}'): ")).map_err(err)?;
        x_ranges.push(padded(bx, &format!("panel {k} x")).map_err(err)?);
        by = (by.0.min(b.0), by.1.max(b.1));
    }
    let yr = padded(by, "y").map_err(err)?;
    let layout = &PANEL_LAYOUT;
    let rect = plot_rect(
        (PANEL_WIDTH, PLOT_HEIGHT - TITLE_BAND - PANEL_TITLE_BAND),
        layout,
    );
    let mut headroom = 0.0f64;
    for ((_, series), &xr) in panels.iter().zip(&x_ranges) {
        headroom = headroom.max(legend_headroom(series, rect, xr, yr).map_err(err)?);
    }
    let yr = with_headroom(yr, headroom);
    let width = PANEL_WIDTH * panels.len() as u32;
    write_atomic_png(path, |tmp| {
        let root = BitMapBackend::new(tmp, (width, PLOT_HEIGHT)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let (band, body) = root.split_vertically(TITLE_BAND);
        draw_band_title(&band, title, 28, true)?;
        let cells = body.split_evenly((1, panels.len()));
        for (k, ((name, series), cell)) in panels.iter().zip(&cells).enumerate() {
            let y_desc = if k == 0 { y_label } else { "" };
            let (pband, pbody) = cell.split_vertically(PANEL_TITLE_BAND);
            draw_line_panel(
                &pband,
                &pbody,
                (name, 22, false),
                x_label,
                y_desc,
                x_ranges[k],
                yr,
                series,
                layout,
            )?;
        }
        root.present().map_err(draw_err)
    })
}

/// Like [`plot_panels`], but each panel has its own y range and y label (`(title, y label,
/// series)`): for quantities of different units side by side (a bulk measurement's volume
/// fraction, coordination, order and energy against time).
///
/// Errors (nothing is written): as [`plot_panels`].
pub fn plot_panels_own_y(
    path: &Path,
    title: &str,
    x_label: &str,
    panels: &[(String, String, Vec<Series>)],
) -> Result<(), OutputError> {
    let err = |m: String| plot_error(path, m);
    prepare_panels(path, panels.len())?;
    let layout = &PANEL_LAYOUT;
    let rect = plot_rect(
        (PANEL_WIDTH, PLOT_HEIGHT - TITLE_BAND - PANEL_TITLE_BAND),
        layout,
    );
    let mut ranges = Vec::with_capacity(panels.len());
    for (k, (name, _, series)) in panels.iter().enumerate() {
        let [bx, by] = data_bounds(series, &format!("panel {k} ('{name}'): ")).map_err(err)?;
        let xr = padded(bx, &format!("panel {k} x")).map_err(err)?;
        let yr = padded(by, &format!("panel {k} y")).map_err(err)?;
        let headroom = legend_headroom(series, rect, xr, yr).map_err(err)?;
        ranges.push((xr, with_headroom(yr, headroom)));
    }
    let width = PANEL_WIDTH * panels.len() as u32;
    write_atomic_png(path, |tmp| {
        let root = BitMapBackend::new(tmp, (width, PLOT_HEIGHT)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let (band, body) = root.split_vertically(TITLE_BAND);
        draw_band_title(&band, title, 28, true)?;
        let cells = body.split_evenly((1, panels.len()));
        for (k, ((name, y_label, series), cell)) in panels.iter().zip(&cells).enumerate() {
            let (pband, pbody) = cell.split_vertically(PANEL_TITLE_BAND);
            draw_line_panel(
                &pband,
                &pbody,
                (name, 22, false),
                x_label,
                y_label,
                ranges[k].0,
                ranges[k].1,
                series,
                layout,
            )?;
        }
        root.present().map_err(draw_err)
    })
}

/// Outline of a stadium (rectangle with semicircular ends) around the segment
/// `c ± h·a`, radius `r`, as a closed polygon.
fn stadium(c: (f64, f64), a: (f64, f64), h: f64, r: f64) -> Vec<(f64, f64)> {
    const ARC: usize = 20;
    let n = a.0.hypot(a.1);
    let u = if n > 1e-12 {
        (a.0 / n, a.1 / n)
    } else {
        (1.0, 0.0)
    };
    let v = (-u.1, u.0);
    let e1 = (c.0 - a.0 * h, c.1 - a.1 * h);
    let e2 = (c.0 + a.0 * h, c.1 + a.1 * h);
    let mut pts = Vec::with_capacity(2 * ARC + 3);
    for (e, start) in [(e2, -PI / 2.0), (e1, PI / 2.0)] {
        for k in 0..=ARC {
            let t = start + PI * k as f64 / ARC as f64;
            pts.push((
                e.0 + r * (u.0 * t.cos() + v.0 * t.sin()),
                e.1 + r * (u.1 * t.cos() + v.1 * t.sin()),
            ));
        }
    }
    pts.push(pts[0]);
    pts
}

/// Fill and outline colours of a rod.
fn rod_colors(index: usize, fixed: bool) -> (RGBAColor, RGBAColor) {
    if fixed {
        (
            RGBColor(175, 175, 175).mix(0.9),
            RGBColor(95, 95, 95).to_rgba(),
        )
    } else {
        let (r, g, b) = palette(index);
        let dark = |c: u8| (f64::from(c) * 0.55) as u8;
        (
            RGBColor(r, g, b).mix(0.8),
            RGBColor(dark(r), dark(g), dark(b)).to_rgba(),
        )
    }
}

/// Checks the snapshot data; the message names the snapshot, rod and value.
fn check_snapshots(
    x_range_m: (f64, f64),
    y_range_m: (f64, f64),
    snapshots: &[(f64, Vec<RodOutline>)],
) -> Result<(), String> {
    for (axis, (lo, hi)) in [("x", x_range_m), ("y", y_range_m)] {
        if !(lo.is_finite() && hi.is_finite() && hi > lo) {
            return Err(format!(
                "{axis} range {lo} .. {hi} m must be finite and increasing"
            ));
        }
    }
    if snapshots.is_empty() {
        return Err("no snapshots to draw".to_string());
    }
    if snapshots.len() > MAX_SNAPSHOTS {
        return Err(format!(
            "{} snapshots given, at most {MAX_SNAPSHOTS} fit in one image",
            snapshots.len()
        ));
    }
    if snapshots.iter().all(|(_, rods)| rods.is_empty()) {
        return Err("no rods in any snapshot".to_string());
    }
    for (k, (time, rods)) in snapshots.iter().enumerate() {
        if !time.is_finite() {
            return Err(format!("snapshot {k}: time is {time}"));
        }
        for (i, r) in rods.iter().enumerate() {
            let named = [
                ("center x", r.center[0]),
                ("center y", r.center[1]),
                ("axis x", r.axis[0]),
                ("axis y", r.axis[1]),
                ("half_length", r.half_length),
                ("radius", r.radius),
            ];
            if let Some((name, v)) = super::first_non_finite(&named) {
                return Err(format!(
                    "snapshot {k} (t = {time} s), rod {i}: {name} is {v}"
                ));
            }
            if r.half_length < 0.0 || r.radius <= 0.0 {
                return Err(format!(
                    "snapshot {k} (t = {time} s), rod {i}: half_length {} m must be >= 0 and radius {} m > 0",
                    r.half_length, r.radius
                ));
            }
        }
    }
    Ok(())
}

/// Widens the shorter of two ranges (about its centre) so that a plot area of
/// `pw`×`ph` pixels shows both at the same scale.
fn equal_aspect(x: (f64, f64), y: (f64, f64), pw: f64, ph: f64) -> ((f64, f64), (f64, f64)) {
    let (w, h) = (x.1 - x.0, y.1 - y.0);
    if w / pw >= h / ph {
        let nh = w / pw * ph;
        let c = 0.5 * (y.0 + y.1);
        (x, (c - 0.5 * nh, c + 0.5 * nh))
    } else {
        let nw = h / ph * pw;
        let c = 0.5 * (x.0 + x.1);
        ((c - 0.5 * nw, c + 0.5 * nw), y)
    }
}

const SNAP_LAYOUT: Layout = Layout {
    margin_top: 6,
    margin_bottom: 8,
    margin_left: 8,
    margin_right: 22,
    x_label_area: 58,
    y_label_area: 80,
    x_ticks: 7,
    y_ticks: 6,
    tick_font: 15,
    desc_font: 17,
};
/// Largest and smallest side of the plotting area of one snapshot (px).
const SNAP_MAX_SIDE: f64 = 520.0;
const SNAP_MIN_SIDE: f64 = 170.0;

/// Draws top views of rods lying on a plane at several times into one PNG at
/// `path`: one panel per snapshot (up to 3 per row, as many rows as needed, at most
/// 36 snapshots), titled `t = 0.250 s`, under the overall `title`. Each rod is a
/// filled stadium (length `2·half_length` plus the caps, width `2·radius`) with a
/// 2 px outline so that even thin rods stay visible; fixed rods are grey, free rods
/// take colour [`palette`]`(index in the list)`, the same in every panel. Axes are
/// in millimetres at equal scale (x down-slope, y across) and show at least
/// `x_range_m` × `y_range_m` (given in metres; the shorter side is widened to keep
/// the panel from being thinner than about 170 px).
///
/// Errors (nothing is written): a bad range, no snapshots, too many, no rods at
/// all, or a non-finite or negative size (the message names snapshot and rod).
pub fn plot_snapshots(
    path: &Path,
    title: &str,
    x_range_m: (f64, f64),
    y_range_m: (f64, f64),
    snapshots: &[(f64, Vec<RodOutline>)],
) -> Result<(), OutputError> {
    register_fonts().map_err(|m| plot_error(path, m))?;
    check_snapshots(x_range_m, y_range_m, snapshots).map_err(|m| plot_error(path, m))?;
    let mm = |(a, b): (f64, f64)| (a * 1e3, b * 1e3);
    let (xr, yr) = (mm(x_range_m), mm(y_range_m));
    let (w, h) = (xr.1 - xr.0, yr.1 - yr.0);
    if !(w.is_finite() && h.is_finite()) {
        return Err(plot_error(path, "ranges too large to draw".to_string()));
    }
    let scale = (SNAP_MAX_SIDE / w).min(SNAP_MAX_SIDE / h);
    let pw = (w * scale).max(SNAP_MIN_SIDE).round() as u32;
    let ph = (h * scale).max(SNAP_MIN_SIDE).round() as u32;
    let l = &SNAP_LAYOUT;
    let panel_w = pw + l.y_label_area + l.margin_left + l.margin_right;
    let panel_h = PANEL_TITLE_BAND + l.margin_top + ph + l.x_label_area + l.margin_bottom;
    let cols = snapshots.len().min(3);
    let rows = snapshots.len().div_ceil(3);
    let width = (panel_w * cols as u32).max(480);
    let height = TITLE_BAND + panel_h * rows as u32;
    let (xr, yr) = equal_aspect(xr, yr, f64::from(pw), f64::from(ph));

    write_atomic_png(path, |tmp| {
        let root = BitMapBackend::new(tmp, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let (band, body) = root.split_vertically(TITLE_BAND);
        draw_band_title(&band, title, 26, true)?;
        let (grid, _) = body.split_horizontally(panel_w * cols as u32);
        let cells = grid.split_evenly((rows, 3.min(cols)));
        for ((time, rods), cell) in snapshots.iter().zip(&cells) {
            let (tband, chart_area) = cell.split_vertically(PANEL_TITLE_BAND);
            draw_band_title(&tband, &format!("t = {time:.3} s"), 19, false)?;
            let mut chart = build_chart(
                &chart_area,
                "x, down-slope (mm)",
                "y, across (mm)",
                xr,
                yr,
                l,
            )?;
            for (i, r) in rods.iter().enumerate() {
                let outline = stadium(
                    (r.center[0] * 1e3, r.center[1] * 1e3),
                    (r.axis[0], r.axis[1]),
                    r.half_length * 1e3,
                    r.radius * 1e3,
                );
                let (fill, edge) = rod_colors(i, r.fixed);
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        outline.clone(),
                        fill.filled(),
                    )))
                    .map_err(draw_err)?;
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        outline,
                        ShapeStyle {
                            color: edge,
                            filled: false,
                            stroke_width: 2,
                        },
                    )))
                    .map_err(draw_err)?;
            }
        }
        root.present().map_err(draw_err)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::output::{list_dir, test_dir};

    const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];

    fn assert_png(path: &Path, min_bytes: usize) -> (u32, u32) {
        let bytes = std::fs::read(path).unwrap();
        assert_eq!(bytes[..8], PNG_SIGNATURE, "not a PNG: {}", path.display());
        assert!(bytes.len() > min_bytes, "{} bytes only", bytes.len());
        // IHDR: width and height, big endian, right after the signature and chunk header.
        let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
        let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
        (w, h)
    }

    fn sine(label: &str, k: usize, dashed: bool) -> Series {
        Series {
            label: label.to_string(),
            points: (0..200)
                .map(|i| {
                    let t = i as f64 * 0.005;
                    (t, 0.01 * k as f64 + 0.02 * (t * 6.0 + k as f64).sin())
                })
                .collect(),
            color: palette(k),
            dashed,
        }
    }

    #[test]
    fn line_plot_is_a_png() {
        let dir = test_dir("plot-lines");
        let path = dir.join("x.png");
        let series = vec![sine("rod 0", 0, false), sine("rod 1", 1, true)];
        plot_lines(&path, "x of every rod", "time t (s)", "x (m)", &series).unwrap();
        assert_eq!(assert_png(&path, 10_000), (1200, 800));
        assert_eq!(list_dir(&dir), vec!["x.png"]);
    }

    #[test]
    fn panels_are_a_png() {
        let dir = test_dir("plot-panels");
        let path = dir.join("p.png");
        let panels = vec![
            ("paper law".to_string(), vec![sine("normal", 0, false)]),
            ("stock rapier".to_string(), vec![sine("normal", 0, true)]),
        ];
        plot_panels(&path, "force", "time t (s)", "F (N)", &panels).unwrap();
        assert_eq!(assert_png(&path, 10_000), (1200, 800));
    }

    #[test]
    fn snapshot_plot_is_a_png() {
        let dir = test_dir("plot-snap");
        let path = dir.join("s.png");
        let rods = vec![
            RodOutline {
                center: [0.0, 0.0],
                axis: [1.0, 0.0],
                half_length: 0.0565,
                radius: 0.002,
                fixed: true,
            },
            RodOutline {
                center: [0.03, 0.01],
                axis: [0.8, 0.6],
                half_length: 0.0565,
                radius: 0.002,
                fixed: false,
            },
        ];
        let snaps: Vec<_> = (0..4).map(|k| (k as f64 * 0.25, rods.clone())).collect();
        plot_snapshots(&path, "top view", (-0.075, 0.075), (-0.03, 0.03), &snaps).unwrap();
        let (w, h) = assert_png(&path, 5_000);
        assert!(w >= 480 && h > 300, "{w}x{h}");
        assert_eq!(list_dir(&dir), vec!["s.png"]);
    }

    #[test]
    fn bad_input_is_an_error_not_a_panic() {
        let dir = test_dir("plot-bad");
        let path = dir.join("bad.png");
        let e = plot_lines(&path, "t", "x", "y", &[]).unwrap_err();
        assert!(e.to_string().contains("no series"), "{e}");
        let mut s = sine("rod 3", 3, false);
        s.points[7].1 = f64::NAN;
        let e = plot_lines(&path, "t", "x", "y", &[s]).unwrap_err();
        assert!(e.to_string().contains("('rod 3') point 7: y is NaN"), "{e}");
        let empty = Series {
            label: "e".into(),
            points: vec![],
            color: palette(0),
            dashed: false,
        };
        assert!(plot_lines(&path, "t", "x", "y", std::slice::from_ref(&empty)).is_err());
        assert!(plot_panels(&path, "t", "x", "y", &[]).is_err());
        let e = plot_panels(&path, "t", "x", "y", &[("a".into(), vec![empty])]).unwrap_err();
        assert!(e.to_string().contains("panel 0 ('a')"), "{e}");
        assert!(plot_snapshots(&path, "t", (0.0, 1.0), (0.0, 1.0), &[]).is_err());
        assert!(plot_snapshots(&path, "t", (1.0, 0.0), (0.0, 1.0), &[(0.0, vec![])]).is_err());
        let bad_rod = RodOutline {
            center: [f64::NAN, 0.0],
            axis: [1.0, 0.0],
            half_length: 0.05,
            radius: 0.002,
            fixed: false,
        };
        let e = plot_snapshots(&path, "t", (0.0, 1.0), (0.0, 1.0), &[(0.5, vec![bad_rod])])
            .unwrap_err();
        assert!(e.to_string().contains("rod 0: center x is NaN"), "{e}");
        assert!(list_dir(&dir).is_empty());
    }

    #[test]
    fn single_point_and_flat_data_are_drawn() {
        let dir = test_dir("plot-flat");
        let path = dir.join("flat.png");
        let s = Series {
            label: "one".into(),
            points: vec![(1.0, 0.0)],
            color: palette(2),
            dashed: false,
        };
        plot_lines(&path, "flat", "x", "y", &[s]).unwrap();
        assert_png(&path, 5_000);
        let almost_flat = Series {
            label: String::new(),
            points: vec![(0.0, 1.0), (1.0, 1.0 + 1e-15), (2.0, 1.0)],
            color: palette(3),
            dashed: true,
        };
        plot_lines(&path, "flat", "x", "y", &[almost_flat]).unwrap();
        assert_png(&path, 5_000);
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick_label(0.25, 0.05, 1.0), "0.25");
        assert_eq!(tick_label(0.2, 0.2, 1.0), "0.2");
        assert_eq!(tick_label(50.0, 25.0, 75.0), "50");
        assert_eq!(tick_label(50.0, 20.0, 75.0), "50");
        assert_eq!(tick_label(2e-5, 1e-5, 1e-4), "2.0e-5");
        assert_eq!(tick_label(1e-20, 0.1, 1.0), "0.0");
        let step = tick_step(-0.06, 0.16, 10);
        assert!((step - 0.05).abs() < 1e-12, "{step}");
    }

    #[test]
    fn stadium_spans_length_and_width() {
        let p = stadium((0.0, 0.0), (1.0, 0.0), 56.5, 2.0);
        let xmax = p.iter().map(|q| q.0).fold(f64::MIN, f64::max);
        let ymax = p.iter().map(|q| q.1).fold(f64::MIN, f64::max);
        assert!((xmax - 58.5).abs() < 1e-9 && (ymax - 2.0).abs() < 1e-9);
        assert_eq!(p.first(), p.last());
    }

    #[test]
    fn equal_aspect_keeps_scale() {
        let (x, y) = equal_aspect((0.0, 150.0), (0.0, 10.0), 500.0, 200.0);
        assert_eq!(x, (0.0, 150.0));
        assert!(((x.1 - x.0) / 500.0 - (y.1 - y.0) / 200.0).abs() < 1e-12);
        assert!(y.0 < 0.0 && y.1 > 10.0);
    }
}
