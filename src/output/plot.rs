//! Line plots as PNG, shared by every command that draws a figure.
//!
//! One small description (`Panel`s of `Series`), drawn by `save_panels` with plotters
//! on a bitmap with the font shipped in `assets/fonts/` (no system fonts needed, so
//! plots look the same on CI and on a laptop).

use crate::error::{Error, Result};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

pub(crate) fn register_font() {
    REGISTER.call_once(|| {
        // The font is compiled in; registration fails only on a corrupt file.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    Line,
    Dashed,
    Points,
}

#[derive(Debug, Clone)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub style: Style,
    /// Index into the palette; `None` = the series' position.
    pub color: Option<usize>,
}

impl Series {
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            label: label.into(),
            points,
            style: Style::Line,
            color: None,
        }
    }
    pub fn dashed(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            style: Style::Dashed,
            ..Series::line(label, points)
        }
    }
    pub fn points(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            style: Style::Points,
            ..Series::line(label, points)
        }
    }
    pub fn with_color(mut self, c: usize) -> Self {
        self.color = Some(c);
        self
    }
}

#[derive(Debug, Clone, Default)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Vertical marker lines (x, label).
    pub vlines: Vec<(f64, String)>,
    /// Horizontal marker lines (y, label).
    pub hlines: Vec<(f64, String)>,
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    /// Equal scales on both axes (phase-space plots).
    pub square: bool,
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

fn range_of(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo <= 1e-300_f64.max(1e-12 * hi.abs().max(lo.abs())) {
        let d = if hi == 0.0 { 1.0 } else { 0.05 * hi.abs() };
        return (lo - d, hi + d);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// The panel's chart: its coordinates over `x_range` × `y_range`, on which the guide
/// lines, series and legend are drawn.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// One panel: axes, ticks, each series and the guide lines, in plotters' order of
/// drawing (later elements are painted over earlier ones).
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    p: &Panel,
) -> std::result::Result<(), String>
where
    DB::ErrorType: 'static,
{
    let (x_range, y_range) = panel_ranges(p);
    let mut chart = draw_axes(area, p, x_range, y_range)?;
    draw_guides(&mut chart, p, x_range, y_range)?;
    if draw_each_series(&mut chart, p)? {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// The panel's x and y ranges: as given, or padded around the data (and, for y, the
/// horizontal guide lines); a square panel gets the larger span on both axes, about
/// the same centres.
fn panel_ranges(p: &Panel) -> ((f64, f64), (f64, f64)) {
    let mut x_range = p
        .x_range
        .unwrap_or_else(|| range_of(p.series.iter().flat_map(|s| s.points.iter().map(|q| q.0))));
    let mut y_range = p.y_range.unwrap_or_else(|| {
        range_of(
            p.series
                .iter()
                .flat_map(|s| s.points.iter().map(|q| q.1))
                .chain(p.hlines.iter().map(|h| h.0)),
        )
    });
    if p.square {
        let cx = 0.5 * (x_range.0 + x_range.1);
        let cy = 0.5 * (y_range.0 + y_range.1);
        let half = 0.5 * (x_range.1 - x_range.0).max(y_range.1 - y_range.0);
        x_range = (cx - half, cx + half);
        y_range = (cy - half, cy + half);
    }
    (x_range, y_range)
}

/// The caption, the axes with their labels and the ticks.
fn draw_axes<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, plotters::coord::Shift>,
    p: &Panel,
    x_range: (f64, f64),
    y_range: (f64, f64),
) -> std::result::Result<Chart<'a, DB>, String>
where
    DB::ErrorType: 'static,
{
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(80)
        .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .label_style(("sans-serif", 13))
        .y_label_formatter(&|v| format_axis_tick(*v, y_range.1 - y_range.0))
        .x_label_formatter(&|v| format_axis_tick(*v, x_range.1 - x_range.0))
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(chart)
}

/// The guide lines in grey: each vertical one dashed across the panel with its label
/// near the top (stacked downwards so neighbours do not overlap), then each
/// horizontal one solid.
fn draw_guides<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    p: &Panel,
    x_range: (f64, f64),
    y_range: (f64, f64),
) -> std::result::Result<(), String>
where
    DB::ErrorType: 'static,
{
    for (k, (x, label)) in p.vlines.iter().enumerate() {
        let c = PALETTE[7];
        chart
            .draw_series(DashedLineSeries::new(
                [(*x, y_range.0), (*x, y_range.1)],
                6,
                4,
                c.stroke_width(1),
            ))
            .map_err(|e| e.to_string())?;
        if !label.is_empty() {
            let y = y_range.1 - (0.06 + 0.06 * k as f64) * (y_range.1 - y_range.0);
            chart
                .draw_series(std::iter::once(Text::new(
                    label.clone(),
                    (*x, y),
                    ("sans-serif", 13).into_font().color(&BLACK),
                )))
                .map_err(|e| e.to_string())?;
        }
    }
    for (y, _) in &p.hlines {
        chart
            .draw_series(LineSeries::new(
                [(x_range.0, *y), (x_range.1, *y)],
                PALETTE[7].stroke_width(1),
            ))
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Each series in its style and palette colour, its non-finite points left out, and
/// its legend entry if it has a label. Returns whether any series has one (whether
/// the panel needs a legend).
fn draw_each_series<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    p: &Panel,
) -> std::result::Result<bool, String>
where
    DB::ErrorType: 'static,
{
    let mut any_label = false;
    for (k, s) in p.series.iter().enumerate() {
        let c = PALETTE[s.color.unwrap_or(k) % PALETTE.len()];
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|q| q.0.is_finite() && q.1.is_finite())
            .collect();
        let anno = match s.style {
            Style::Line => chart
                .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                .map_err(|e| e.to_string())?,
            Style::Dashed => chart
                .draw_series(DashedLineSeries::new(pts, 8, 5, c.stroke_width(2)))
                .map_err(|e| e.to_string())?,
            Style::Points => chart
                .draw_series(pts.into_iter().map(|q| Circle::new(q, 3, c.filled())))
                .map_err(|e| e.to_string())?,
        };
        if !s.label.is_empty() {
            any_label = true;
            anno.label(s.label.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
            });
        }
    }
    Ok(any_label)
}

/// A tick on an axis spanning `span`: the axis places ticks at lo + k·step, so the
/// tick meant as 0 arrives as round-off (−2.78e-17 on an axis of span 1); anything
/// below a millionth of the span is that zero.
pub(crate) fn format_axis_tick(v: f64, span: f64) -> String {
    if span.is_finite() && v.abs() <= 1e-6 * span.abs() {
        return "0".into();
    }
    format_tick(v)
}

pub(crate) fn format_tick(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e4).contains(&a) {
        format!("{v:.2e}")
    } else {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    }
}

/// Draw `panels` stacked vertically (or in `cols` columns) into a PNG at `path`.
pub fn save_panels(
    path: &Path,
    panels: &[Panel],
    cols: usize,
    panel_size: (u32, u32),
) -> Result<()> {
    register_font();
    let cols = cols.max(1);
    let rows = panels.len().div_ceil(cols).max(1);
    let size = (panel_size.0 * cols as u32, panel_size.1 * rows as u32);
    let root = BitMapBackend::new(path, size).into_drawing_area();
    let err = |e: String| Error::Run(format!("plot {}: {e}", path.display()));
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let areas = root.split_evenly((rows, cols));
    for (p, a) in panels.iter().zip(areas.iter()) {
        draw_panel(a, p).map_err(err)?;
    }
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}

/// One panel, 900×600.
pub fn save_panel(path: &Path, panel: &Panel) -> Result<()> {
    save_panels(path, std::slice::from_ref(panel), 1, (900, 600))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_zero_tick_reads_0_not_round_off() {
        assert_eq!(format_axis_tick(-2.78e-17, 1.0), "0");
        assert_eq!(format_axis_tick(3.3e-25, 4e-8), "0");
        // Small values on an axis of small span keep their value.
        assert_eq!(format_axis_tick(-2.5e-9, 1e-8), "-2.50e-9");
        assert_eq!(format_axis_tick(0.25, 1.0), "0.25");
        assert_eq!(format_axis_tick(0.0, 0.0), "0");
    }

    #[test]
    fn writes_a_png_with_the_expected_size() {
        let dir = std::env::temp_dir().join(format!("lindblad-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("p.png");
        let pts: Vec<(f64, f64)> = (0..50)
            .map(|k| (k as f64, (k as f64 * 0.2).sin()))
            .collect();
        let panel = Panel {
            title: "sin".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            series: vec![Series::line("sin", pts)],
            vlines: vec![(10.0, "mark".into())],
            ..Default::default()
        };
        save_panels(&path, &[panel.clone(), panel], 1, (400, 300)).unwrap();
        let img = image::open(&path).unwrap();
        assert_eq!((img.width(), img.height()), (400, 600));
        if std::env::var_os("LINDBLAD_KEEP_TEST_OUTPUT").is_none() {
            std::fs::remove_dir_all(&dir).ok();
        }
    }
}
