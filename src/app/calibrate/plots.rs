//! The calibration's pictures: measured against fitted positions over time, and the
//! objective over the parameters (every run's rms residual against each parameter, with the
//! Gauss-Newton parabola whose curvature gives the uncertainty; for two parameters also a map
//! of the runs with the fitted point and its 1σ and 2σ ellipses). Drawn with plotters and the
//! embedded font of [`crate::app::output::register_fonts`], written whole.

use crate::app::output::{palette, register_fonts, write_atomic_png, OutputError, Series};
use plotters::prelude::*;
use std::path::Path;

/// A scatter of dots, with lines over it.
#[derive(Clone, Debug)]
pub struct ScatterPanel {
    /// Panel title.
    pub title: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// Dots: x, y, colour.
    pub dots: Vec<(f64, f64, (u8, u8, u8))>,
    /// Lines (dashed ones drawn dashed).
    pub lines: Vec<Series>,
}

const PANEL_W: u32 = 700;
const PANEL_H: u32 = 620;
/// Narrowest image (px): room for the title of a single panel.
const MIN_WIDTH: u32 = 1100;

fn bounds(panel: &ScatterPanel) -> Option<((f64, f64), (f64, f64))> {
    let pts = panel
        .dots
        .iter()
        .map(|d| (d.0, d.1))
        .chain(panel.lines.iter().flat_map(|s| s.points.iter().copied()));
    let (mut x, mut y) = ((f64::MAX, f64::MIN), (f64::MAX, f64::MIN));
    for (a, b) in pts.filter(|(a, b)| a.is_finite() && b.is_finite()) {
        x = (x.0.min(a), x.1.max(a));
        y = (y.0.min(b), y.1.max(b));
    }
    let pad = |(lo, hi): (f64, f64)| {
        let span = if hi > lo {
            hi - lo
        } else {
            lo.abs().max(1e-12)
        };
        (lo - 0.05 * span, hi + 0.05 * span)
    };
    (x.0 <= x.1).then(|| (pad(x), pad(y)))
}

/// Draws panels side by side into one PNG.
pub fn scatter_panels(
    path: &Path,
    title: &str,
    panels: &[ScatterPanel],
) -> Result<(), OutputError> {
    let err = |message: String| OutputError::Plot {
        path: path.to_path_buf(),
        message,
    };
    register_fonts().map_err(err)?;
    let ranges: Vec<_> = panels
        .iter()
        .map(|p| bounds(p).ok_or_else(|| err(format!("panel '{}' has no finite point", p.title))))
        .collect::<Result<_, _>>()?;
    if panels.is_empty() {
        return Err(err("no panels".to_string()));
    }
    let width = (PANEL_W * panels.len() as u32).max(MIN_WIDTH);
    write_atomic_png(path, |tmp| {
        let e = |x: String| x;
        let root = BitMapBackend::new(tmp, (width, PANEL_H + 50)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
        let (band, body) = root.split_vertically(50);
        band.titled(title, ("sans-serif", 26).into_font())
            .map_err(|x| e(x.to_string()))?;
        for (cell, (panel, (xr, yr))) in body
            .split_evenly((1, panels.len()))
            .iter()
            .zip(panels.iter().zip(&ranges))
        {
            let mut chart = ChartBuilder::on(cell)
                .caption(&panel.title, ("sans-serif", 20).into_font())
                .margin(12)
                .x_label_area_size(55)
                .y_label_area_size(95)
                .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
                .map_err(|x| e(x.to_string()))?;
            chart
                .configure_mesh()
                .x_desc(panel.x_label.as_str())
                .y_desc(panel.y_label.as_str())
                .x_labels(6)
                .y_labels(8)
                .label_style(("sans-serif", 16).into_font())
                .axis_desc_style(("sans-serif", 18).into_font())
                .light_line_style(RGBColor(238, 238, 238))
                .draw()
                .map_err(|x| e(x.to_string()))?;
            chart
                .draw_series(
                    panel
                        .dots
                        .iter()
                        .filter(|d| d.0.is_finite() && d.1.is_finite())
                        .map(|&(x, y, (r, g, b))| {
                            Circle::new((x, y), 3, RGBColor(r, g, b).filled())
                        }),
                )
                .map_err(|x| e(x.to_string()))?;
            for s in &panel.lines {
                let (r, g, b) = s.color;
                let style = RGBColor(r, g, b).stroke_width(2);
                let pts: Vec<(f64, f64)> = s
                    .points
                    .iter()
                    .copied()
                    .filter(|p| p.0.is_finite() && p.1.is_finite())
                    .collect();
                let drawn = if s.dashed {
                    chart.draw_series(DashedLineSeries::new(pts, 8, 6, style))
                } else {
                    chart.draw_series(LineSeries::new(pts, style))
                };
                let drawn = drawn.map_err(|x| e(x.to_string()))?;
                if !s.label.is_empty() {
                    drawn.label(s.label.as_str()).legend(move |(x, y)| {
                        PathElement::new(
                            vec![(x, y), (x + 20, y)],
                            RGBColor(r, g, b).stroke_width(2),
                        )
                    });
                }
            }
            if panel.lines.iter().any(|s| !s.label.is_empty()) {
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .label_font(("sans-serif", 15).into_font())
                    .draw()
                    .map_err(|x| e(x.to_string()))?;
            }
        }
        root.present().map_err(|x| e(x.to_string()))
    })
}

/// A colour from blue (t = 0) to red (t = 1) through yellow, for values on a map.
pub fn heat(t: f64) -> (u8, u8, u8) {
    let t = t.clamp(0.0, 1.0);
    let lerp = |a: f64, b: f64, s: f64| (a + (b - a) * s).round() as u8;
    if t < 0.5 {
        let s = t / 0.5;
        (
            lerp(49.0, 250.0, s),
            lerp(54.0, 220.0, s),
            lerp(149.0, 60.0, s),
        )
    } else {
        let s = (t - 0.5) / 0.5;
        (
            lerp(250.0, 200.0, s),
            lerp(220.0, 30.0, s),
            lerp(60.0, 40.0, s),
        )
    }
}

/// The fit's colour for lines and the fitted point.
pub fn fit_color() -> (u8, u8, u8) {
    palette(3)
}
