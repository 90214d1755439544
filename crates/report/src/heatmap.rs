//! The calibration heatmap: an error (e.g. the relative error of E_T against truth) over two
//! analysis parameters (e.g. LK window size x backtracking threshold, the paper's calibration
//! that chose 30 px and 10 px), each cell numbered and the best (lowest) cell outlined.

use crate::colorbar::draw_colorbar;
use crate::colormap::{text_on, Scale};
use crate::output::{finite_range, render_png, text, titled, DrawResult, Root};
use crate::Error;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// A heatmap of `values[row][col]`: rows labelled by `y_labels` (first row on top), columns by
/// `x_labels`.
#[derive(Debug, Clone, PartialEq)]
pub struct HeatmapPlot {
    /// Drawn above the map.
    pub title: String,
    /// Column parameter, e.g. "window size (px)".
    pub x_name: String,
    /// Row parameter, e.g. "backtracking threshold (px)".
    pub y_name: String,
    /// Text under each column, one per column of `values`, e.g. the window sizes "10", "30".
    pub x_labels: Vec<String>,
    /// Text beside each row, one per row of `values`, first row on top.
    pub y_labels: Vec<String>,
    /// `[rows][cols]`; NaN cells are drawn grey and numbered "–".
    pub values: Vec<Vec<f64>>,
    /// Colour-bar label, e.g. "relative error of E_T".
    pub value_label: String,
    /// Figure size in pixels (width, height).
    pub size: (u32, u32),
}

impl HeatmapPlot {
    /// Default figure size in pixels.
    pub const SIZE: (u32, u32) = (900, 650);
}

/// Colour of cells with no value.
const NAN_GREY: RGBColor = RGBColor(200, 200, 200);
/// Outline of the best cell.
const BEST: RGBColor = RGBColor(230, 20, 20);
/// Width of the colour bar column in pixels.
const COLORBAR_W: u32 = 140;

/// Draw `plot` as a PNG at `path`, the lowest finite cell outlined in red.
pub fn heatmap_figure(path: &Path, plot: &HeatmapPlot) -> Result<(), Error> {
    let (rows, cols) = (plot.y_labels.len(), plot.x_labels.len());
    if rows == 0 || cols == 0 {
        return Err(Error::invalid(path, "a heatmap needs at least one row and one column label"));
    }
    if plot.values.len() != rows {
        return Err(Error::invalid(path, format!("{} rows of values for {rows} row labels", plot.values.len())));
    }
    if let Some((r, row)) = plot.values.iter().enumerate().find(|(_, row)| row.len() != cols) {
        return Err(Error::invalid(path, format!("row {r} has {} values for {cols} column labels", row.len())));
    }
    let (lo, hi) = finite_range(plot.values.iter().flatten().copied()).unwrap_or((0.0, 1.0));
    let best = best_cell(&plot.values);
    render_png(path, plot.size, |root| draw(root, plot, Scale { lo, hi }, best))
}

/// (row, col) of the lowest finite value, the first in row-major order on ties.
fn best_cell(values: &[Vec<f64>]) -> Option<(usize, usize)> {
    let cells = values.iter().enumerate().flat_map(|(r, row)| row.iter().enumerate().map(move |(c, &v)| (r, c, v)));
    cells
        .filter(|(_, _, v)| v.is_finite())
        .fold(None, |best: Option<(usize, usize, f64)>, (r, c, v)| match best {
            Some((_, _, b)) if b <= v => best,
            _ => Some((r, c, v)),
        })
        .map(|(r, c, _)| (r, c))
}

/// A cell value as it is written: three decimals below 1, three or four digits up to 1000,
/// scientific notation beyond or for tiny values, "–" for NaN.
fn number(v: f64) -> String {
    if !v.is_finite() {
        return "–".to_string();
    }
    let a = v.abs();
    match a {
        _ if a >= 1000.0 || (a < 0.001 && a > 0.0) => format!("{v:.2e}"),
        _ if a >= 100.0 => format!("{v:.0}"),
        _ if a >= 10.0 => format!("{v:.1}"),
        _ if a >= 1.0 => format!("{v:.2}"),
        _ => format!("{v:.3}"),
    }
}

fn draw(root: &Root, plot: &HeatmapPlot, scale: Scale, best: Option<(usize, usize)>) -> DrawResult {
    let (rows, cols) = (plot.y_labels.len(), plot.x_labels.len());
    let body = titled(root, &plot.title, 22.0)?;
    let (map, bar) = body.split_horizontally(plot.size.0.saturating_sub(COLORBAR_W));
    // Cell (r, c) spans x in [c, c + 1] and y in [rows - 1 - r, rows - r]: the first row on top.
    let mut chart = ChartBuilder::on(&map)
        .margin(10)
        .x_label_area_size(60)
        .y_label_area_size(100)
        .build_cartesian_2d(0.0..cols as f64, 0.0..rows as f64)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(0)
        .y_labels(0)
        .x_desc(plot.x_name.as_str())
        .y_desc(plot.y_name.as_str())
        .axis_desc_style(text(16.0))
        .draw()?;
    let y0 = |r: usize| (rows - 1 - r) as f64;
    let cell = |r: usize, c: usize| [(c as f64, y0(r)), (c as f64 + 1.0, y0(r) + 1.0)];
    let colour = |v: f64| {
        if v.is_finite() {
            scale.colour(v)
        } else {
            NAN_GREY
        }
    };
    let cells = || (0..rows).flat_map(|r| (0..cols).map(move |c| (r, c, plot.values[r][c])));
    chart.draw_series(cells().map(|(r, c, v)| Rectangle::new(cell(r, c), colour(v).filled())))?;
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let cell_px = (f64::from(xr.end - xr.start) / cols as f64).min(f64::from(yr.end - yr.start) / rows as f64);
    let size = (cell_px * 0.25).clamp(9.0, 18.0);
    chart.draw_series(cells().map(|(r, c, v)| {
        let mut style = text(size).pos(Pos::new(HPos::Center, VPos::Center));
        style.color = text_on(colour(v)).to_backend_color();
        Text::new(number(v), (c as f64 + 0.5, y0(r) + 0.5), style)
    }))?;
    if let Some((r, c)) = best {
        chart.draw_series(std::iter::once(Rectangle::new(cell(r, c), BEST.stroke_width(4))))?;
    }
    // Parameter values under the columns and left of the rows, at the cells' centres.
    let labels = text(14.0);
    for (c, label) in plot.x_labels.iter().enumerate() {
        let (px, py) = chart.backend_coord(&(c as f64 + 0.5, 0.0));
        root.draw(&PathElement::new(vec![(px, py), (px, py + 5)], BLACK))?;
        root.draw_text(label, &labels.pos(Pos::new(HPos::Center, VPos::Top)), (px, py + 9))?;
    }
    for (r, label) in plot.y_labels.iter().enumerate() {
        let (px, py) = chart.backend_coord(&(0.0, y0(r) + 0.5));
        root.draw(&PathElement::new(vec![(px - 5, py), (px, py)], BLACK))?;
        root.draw_text(label, &labels.pos(Pos::new(HPos::Right, VPos::Center)), (px - 9, py))?;
    }
    draw_colorbar(&bar, scale, &plot.value_label, yr)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn best_cell_is_the_first_lowest_finite_value() {
        let v = vec![vec![0.3, f64::NAN, 0.1], vec![0.1, 0.2, -f64::INFINITY]];
        assert_eq!(best_cell(&v), Some((0, 2)));
        assert_eq!(best_cell(&[vec![f64::NAN]]), None);
    }

    #[test]
    fn numbers() {
        assert_eq!(number(0.0512), "0.051");
        assert_eq!(number(2.345), "2.35");
        assert_eq!(number(12.34), "12.3");
        assert_eq!(number(123.4), "123");
        assert_eq!(number(12345.0), "1.23e4");
        assert_eq!(number(0.0001234), "1.23e-4");
        assert_eq!(number(0.0), "0.000");
        assert_eq!(number(f64::NAN), "–");
    }
}
