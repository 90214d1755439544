//! Profiles along x: measured curves as markers with standard-deviation error bars against
//! ground-truth lines (the paper's Fig. 3, density; Fig. 6, E_T at frames 15, 35, 55).

use crate::colormap::category;
use crate::output::{finite_range, render_png, text, tick, titled, DrawResult, Root};
use crate::Error;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// How a curve is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CurveKind {
    /// A measurement: one marker per point, with its error bar when `std` is given.
    Markers,
    /// The ground truth: a solid line, broken where a value is not finite.
    Line,
}

/// One curve of a profile plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Legend text, e.g. "bottom view" or "frame 15, truth".
    pub label: String,
    /// Positions along the piston axis (mm).
    pub x: Vec<f64>,
    /// Values at `x`; non-finite values are left out.
    pub y: Vec<f64>,
    /// One standard deviation per point, drawn as ±std error bars (markers only).
    pub std: Option<Vec<f64>>,
    /// Markers with error bars (a measurement) or a line (the truth).
    pub kind: CurveKind,
    /// Palette index (`colormap::category`): curves sharing it share a colour, e.g. the truth
    /// line and the measurement of one phase.
    pub colour: usize,
}

impl Curve {
    /// A measured curve drawn as markers, with error bars when `std` is given.
    pub fn markers(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>, std: Option<Vec<f64>>, colour: usize) -> Self {
        Curve { label: label.into(), x, y, std, kind: CurveKind::Markers, colour }
    }

    /// A ground-truth curve drawn as a line.
    pub fn line(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>, colour: usize) -> Self {
        Curve { label: label.into(), x, y, std: None, kind: CurveKind::Line, colour }
    }
}

/// A profile figure: axes, curves and a legend beside the plot.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfilePlot {
    /// Drawn above the plot.
    pub title: String,
    /// e.g. "x (mm)".
    pub x_label: String,
    /// e.g. "ρ (1/mm)" or "E_T ((cm/s)²)".
    pub y_label: String,
    /// The curves, drawn and listed in the legend in this order.
    pub curves: Vec<Curve>,
    /// Figure size in pixels (width, height).
    pub size: (u32, u32),
}

impl ProfilePlot {
    /// Default figure size in pixels.
    pub const SIZE: (u32, u32) = (1000, 600);

    /// A plot with no curves yet, of the default size.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        ProfilePlot {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            curves: Vec::new(),
            size: Self::SIZE,
        }
    }
}

/// Marker radius in pixels.
const MARKER: i32 = 4;
/// An axis range (low, high).
type Span = (f64, f64);
/// Sideways spacing of marker curves in pixels.
const DODGE: i32 = 5;

/// Draw `plot` as a PNG at `path` (the paper's Figs. 3 and 6).
pub fn profile_figure(path: &Path, plot: &ProfilePlot) -> Result<(), Error> {
    let (x_range, y_range) = ranges(path, plot)?;
    render_png(path, plot.size, |root| draw(root, plot, x_range, y_range))
}

/// Check the curves and find the axis ranges: x spans the data with a 2% margin, y includes 0 for non-negative
/// data and the error bars, with a margin on top.
fn ranges(path: &Path, plot: &ProfilePlot) -> Result<(Span, Span), Error> {
    if plot.curves.is_empty() {
        return Err(Error::invalid(path, "a profile figure needs at least one curve"));
    }
    for c in &plot.curves {
        if c.x.len() != c.y.len() {
            return Err(Error::invalid(
                path,
                format!("curve \"{}\": {} x values but {} y values", c.label, c.x.len(), c.y.len()),
            ));
        }
        if let Some(s) = &c.std {
            if s.len() != c.y.len() {
                return Err(Error::invalid(
                    path,
                    format!("curve \"{}\": {} std values for {} points", c.label, s.len(), c.y.len()),
                ));
            }
        }
    }
    let points = || plot.curves.iter().flat_map(|c| points(c).map(move |(x, y, s)| (c, x, y, s)));
    let x = finite_range(points().map(|(_, x, _, _)| x));
    let lows = points().map(|(_, _, y, s)| y - s);
    let highs = points().map(|(_, _, y, s)| y + s);
    let (Some(x), Some(y)) = (x, finite_range(lows.chain(highs))) else {
        return Err(Error::invalid(path, "no curve has a finite point"));
    };
    let lo = if y.0 >= 0.0 { 0.0 } else { y.0 - 0.05 * (y.1 - y.0) };
    let hi = y.1 + 0.08 * (y.1 - lo);
    let pad = 0.02 * (x.1 - x.0);
    Ok(((x.0 - pad, x.1 + pad), (lo, hi)))
}

/// The finite points of a curve as (x, y, std), std 0 when absent or not finite.
fn points(c: &Curve) -> impl Iterator<Item = (f64, f64, f64)> + '_ {
    (0..c.x.len()).filter_map(move |i| {
        let s = c.std.as_ref().map_or(0.0, |s| s[i]);
        let s = if s.is_finite() { s.abs() } else { 0.0 };
        (c.x[i].is_finite() && c.y[i].is_finite()).then_some((c.x[i], c.y[i], s))
    })
}

/// Vertices of the `k`-th marker curve's marker in pixels around its centre: a disc, triangle,
/// square or diamond (cycling), so that curves differ without colour too.
fn marker_outline(k: usize) -> Vec<(i32, i32)> {
    let r = f64::from(MARKER);
    let polygon = |n: usize, radius: f64, phase: f64| {
        (0..n)
            .map(|i| {
                let a = phase + std::f64::consts::TAU * i as f64 / n as f64;
                ((radius * a.cos()).round() as i32, (radius * a.sin()).round() as i32)
            })
            .collect()
    };
    match k % 4 {
        0 => polygon(16, r, 0.0),
        1 => polygon(3, r * 1.4, -std::f64::consts::FRAC_PI_2),
        2 => vec![(-MARKER, -MARKER), (MARKER, -MARKER), (MARKER, MARKER), (-MARKER, MARKER)],
        _ => polygon(4, r * 1.35, 0.0),
    }
}

fn draw(root: &Root, plot: &ProfilePlot, x: Span, y: Span) -> DrawResult {
    let body = titled(root, &plot.title, 24.0)?;
    let label_style = text(14.0);
    // plotters' text-size estimate for this font runs about a fifth short: leave room.
    let widest = plot
        .curves
        .iter()
        .map(|c| root.estimate_text_size(&c.label, &label_style).map(|(w, _)| w))
        .try_fold(0, |m, w| w.map(|w| m.max(w)))?;
    let legend_w = (widest * 13 / 10 + 60).min(plot.size.0 * 2 / 5);
    let (chart_area, legend_area) = body.split_horizontally(plot.size.0 - legend_w);
    let mut chart = ChartBuilder::on(&chart_area)
        .margin(10)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)?;
    chart
        .configure_mesh()
        .x_desc(plot.x_label.as_str())
        .y_desc(plot.y_label.as_str())
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .label_style(text(14.0))
        .axis_desc_style(text(16.0))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()?;

    // Marker curves are spread sideways by a few pixels so that their points and error bars
    // at the same x stay apart.
    let marker_curves = plot.curves.iter().filter(|c| c.kind == CurveKind::Markers).count();
    let (xr, _) = chart.plotting_area().get_pixel_range();
    let px_width = (x.1 - x.0) / f64::from((xr.end - xr.start).max(1));
    let mut marker_index = 0;
    let mut legend = Vec::new();
    for c in &plot.curves {
        let colour = category(c.colour);
        match c.kind {
            CurveKind::Line => {
                for run in finite_runs(c) {
                    chart.draw_series(LineSeries::new(run, colour.stroke_width(2)))?;
                }
                legend.push((c, None));
            }
            CurveKind::Markers => {
                let k = marker_index;
                marker_index += 1;
                let dx = px_width * f64::from(DODGE) * (k as f64 - 0.5 * (marker_curves as f64 - 1.0));
                let bar = colour.stroke_width(1);
                let bars = || points(c).filter(|p| p.2 > 0.0).map(|(x, y, s)| (x + dx, y, s));
                chart.draw_series(bars().map(|(x, y, s)| PathElement::new(vec![(x, y - s), (x, y + s)], bar)))?;
                for sign in [-1.0, 1.0] {
                    chart.draw_series(bars().map(|(x, y, s)| {
                        EmptyElement::at((x, y + sign * s)) + PathElement::new(vec![(-3, 0), (3, 0)], bar)
                    }))?;
                }
                chart.draw_series(points(c).map(|(x, y, _)| {
                    EmptyElement::at((x + dx, y)) + Polygon::new(marker_outline(k), colour.filled())
                }))?;
                legend.push((c, Some(k)));
            }
        }
    }
    draw_legend(&legend_area, &legend, &label_style)
}

/// The curve's points split into runs of consecutive finite values.
fn finite_runs(c: &Curve) -> Vec<Vec<(f64, f64)>> {
    let mut runs = vec![Vec::new()];
    for (&x, &y) in c.x.iter().zip(&c.y) {
        if x.is_finite() && y.is_finite() {
            runs.last_mut().expect("runs is never empty").push((x, y));
        } else if !runs.last().expect("runs is never empty").is_empty() {
            runs.push(Vec::new());
        }
    }
    runs.retain(|r| !r.is_empty());
    runs
}

/// The legend beside the plot: a line or the curve's marker, then its label.
fn draw_legend(area: &Root, entries: &[(&Curve, Option<usize>)], style: &TextStyle) -> DrawResult {
    let row = 24;
    for (i, (c, marker_kind)) in entries.iter().enumerate() {
        let y = 70 + row * i as i32;
        let colour = category(c.colour);
        match marker_kind {
            None => area.draw(&PathElement::new(vec![(8, y), (36, y)], colour.stroke_width(2)))?,
            Some(k) => area.draw(&(EmptyElement::at((22, y)) + Polygon::new(marker_outline(*k), colour.filled())))?,
        }
        area.draw_text(&c.label, &style.pos(Pos::new(HPos::Left, VPos::Center)), (44, y))?;
    }
    Ok(())
}
