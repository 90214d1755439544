//! Space-time maps: x along the piston axis horizontal, frame number (phase bin, repeated for a
//! few periods) vertical from bottom to top, panels side by side on one colour scale, pistons
//! drawn as dark bands (the paper's Figs. 4 and 8: density and E_T, truth | synthetic).

use crate::colorbar::draw_colorbar;
use crate::colormap::Scale;
use crate::output::{finite_range, render_png, text, tick, titled, DrawResult, Root};
use crate::Error;
use plotters::prelude::*;
use std::path::Path;

/// Colour of the cells with no value (NaN: an empty slice or a phase without data).
pub const NAN_GREY: RGBColor = RGBColor(200, 200, 200);
/// Colour of the piston bands.
pub const PISTON_GREY: RGBColor = RGBColor(64, 64, 64);

/// One map of a space-time figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// e.g. "ground truth" or "synthetic".
    pub title: String,
    /// Values per phase bin and slice, `[P][S]` as in profiles.h5; NaN cells are drawn grey.
    pub values: Vec<Vec<f64>>,
}

/// A space-time figure: panels sharing slices, phase bins and one colour bar.
#[derive(Debug, Clone, PartialEq)]
pub struct SpaceTimePlot {
    /// Drawn above the panels.
    pub title: String,
    /// Slice centres along x (mm), increasing, `[S]`.
    pub x_mm: Vec<f64>,
    /// The maps, left to right, all on the same colour scale.
    pub panels: Vec<Panel>,
    /// Colour-bar label, e.g. "ρ (1/mm)" or "E_T ((cm/s)²)".
    pub value_label: String,
    /// How many periods to show: the P phase bins are repeated this many times upwards.
    pub periods: usize,
    /// Inner faces of the left and right piston (mm) per phase bin, `[P]`; the regions outside
    /// them are drawn as dark grey bands. `None`: no pistons drawn.
    pub pistons_mm: Option<Vec<[f64; 2]>>,
    /// Colour scale (low, high); `None`: the finite values of all panels.
    pub range: Option<(f64, f64)>,
    /// Figure size in pixels (width, height).
    pub size: (u32, u32),
}

impl SpaceTimePlot {
    /// A plot of two periods with no pistons, scaled to the data, sized for `panels.len()` panels.
    pub fn new(title: impl Into<String>, x_mm: Vec<f64>, panels: Vec<Panel>, value_label: impl Into<String>) -> Self {
        let width = 150 + 420 * panels.len().max(1) as u32;
        SpaceTimePlot {
            title: title.into(),
            x_mm,
            panels,
            value_label: value_label.into(),
            periods: 2,
            pistons_mm: None,
            range: None,
            size: (width, 700),
        }
    }
}

/// Width of the colour bar column in pixels.
const COLORBAR_W: u32 = 130;

/// Draw `plot` as a PNG at `path` (the paper's Figs. 4 and 8).
pub fn space_time_figure(path: &Path, plot: &SpaceTimePlot) -> Result<(), Error> {
    let geometry = Geometry::new(path, plot)?;
    render_png(path, plot.size, |root| draw(root, plot, &geometry))
}

/// Cell edges along x, the plotted x range and the colour scale, checked against the data.
struct Geometry {
    edges: Vec<f64>,
    x_range: (f64, f64),
    phases: usize,
    scale: Scale,
}

impl Geometry {
    fn new(path: &Path, plot: &SpaceTimePlot) -> Result<Self, Error> {
        let s = plot.x_mm.len();
        if s == 0 || plot.panels.is_empty() || plot.periods == 0 {
            return Err(Error::invalid(path, "a space-time figure needs slices, at least one panel and one period"));
        }
        if plot.x_mm.iter().any(|x| !x.is_finite()) || plot.x_mm.windows(2).any(|w| w[1] <= w[0]) {
            return Err(Error::invalid(path, "slice centres x_mm must be finite and increasing"));
        }
        let phases = plot.panels[0].values.len();
        if phases == 0 {
            return Err(Error::invalid(path, format!("panel \"{}\" has no phase bins", plot.panels[0].title)));
        }
        for p in &plot.panels {
            if p.values.len() != phases {
                return Err(Error::invalid(
                    path,
                    format!("panel \"{}\" has {} phase bins, the first panel {phases}", p.title, p.values.len()),
                ));
            }
            if let Some((k, row)) = p.values.iter().enumerate().find(|(_, r)| r.len() != s) {
                return Err(Error::invalid(
                    path,
                    format!("panel \"{}\", phase bin {k}: {} values for {s} slices", p.title, row.len()),
                ));
            }
        }
        if let Some(pistons) = &plot.pistons_mm {
            if pistons.len() != phases {
                return Err(Error::invalid(
                    path,
                    format!("{} piston positions for {phases} phase bins", pistons.len()),
                ));
            }
            if pistons.iter().flatten().any(|x| !x.is_finite()) {
                return Err(Error::invalid(path, "piston positions must be finite"));
            }
        }
        let edges = cell_edges(&plot.x_mm);
        let width = edges[s] - edges[0];
        let mut x_range = (edges[0], edges[s]);
        if let Some(pistons) = &plot.pistons_mm {
            let pad = width / s as f64;
            for &[left, right] in pistons {
                x_range = (x_range.0.min(left - pad), x_range.1.max(right + pad));
            }
        }
        let (lo, hi) = match plot.range {
            Some((lo, hi)) if lo.is_finite() && hi.is_finite() && lo < hi => (lo, hi),
            Some((lo, hi)) => {
                return Err(Error::invalid(path, format!("colour range ({lo}, {hi}) must be finite and increasing")))
            }
            None => {
                finite_range(plot.panels.iter().flat_map(|p| p.values.iter().flatten().copied())).unwrap_or((0.0, 1.0))
            }
        };
        Ok(Geometry { edges, x_range, phases, scale: Scale { lo, hi } })
    }
}

/// Edges of the cells around increasing centres: midpoints inside, half a spacing outside.
fn cell_edges(x: &[f64]) -> Vec<f64> {
    if x.len() == 1 {
        return vec![x[0] - 0.5, x[0] + 0.5];
    }
    let n = x.len();
    let mut edges = Vec::with_capacity(n + 1);
    edges.push(x[0] - 0.5 * (x[1] - x[0]));
    edges.extend(x.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    edges.push(x[n - 1] + 0.5 * (x[n - 1] - x[n - 2]));
    edges
}

fn draw(root: &Root, plot: &SpaceTimePlot, g: &Geometry) -> DrawResult {
    let body = titled(root, &plot.title, 24.0)?;
    let (maps, bar) = body.split_horizontally(plot.size.0.saturating_sub(COLORBAR_W));
    let rows = g.phases * plot.periods;
    let mut plot_rows = 0..0;
    for (panel, area) in plot.panels.iter().zip(maps.split_evenly((1, plot.panels.len()))) {
        let mut chart = ChartBuilder::on(&area)
            .caption(&panel.title, text(18.0))
            .margin(8)
            .x_label_area_size(50)
            .y_label_area_size(60)
            .build_cartesian_2d(g.x_range.0..g.x_range.1, 0.0..rows as f64)?;
        chart.plotting_area().fill(&NAN_GREY)?;
        chart.draw_series((0..rows).flat_map(|r| {
            let values = &panel.values[r % g.phases];
            (0..values.len()).filter(|&i| values[i].is_finite()).map(move |i| {
                let (x0, x1) = (g.edges[i], g.edges[i + 1]);
                Rectangle::new([(x0, r as f64), (x1, r as f64 + 1.0)], g.scale.colour(values[i]).filled())
            })
        }))?;
        if let Some(pistons) = &plot.pistons_mm {
            chart.draw_series((0..rows).flat_map(|r| {
                let [left, right] = pistons[r % g.phases];
                let (y0, y1) = (r as f64, r as f64 + 1.0);
                [
                    Rectangle::new([(g.x_range.0, y0), (left, y1)], PISTON_GREY.filled()),
                    Rectangle::new([(right, y0), (g.x_range.1, y1)], PISTON_GREY.filled()),
                ]
            }))?;
        }
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (mm)")
            .y_desc("frame")
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| format!("{v:.0}"))
            .label_style(text(14.0))
            .axis_desc_style(text(16.0))
            .draw()?;
        plot_rows = chart.plotting_area().get_pixel_range().1;
    }
    draw_colorbar(&bar, g.scale, &plot.value_label, plot_rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cell_edges_are_midpoints_and_half_spacings() {
        assert_eq!(cell_edges(&[0.0, 1.0, 3.0]), vec![-0.5, 0.5, 2.0, 4.0]);
        assert_eq!(cell_edges(&[2.0]), vec![1.5, 2.5]);
    }

    #[test]
    fn x_range_covers_pistons() {
        let mut plot = SpaceTimePlot::new(
            "t",
            vec![-1.0, 0.0, 1.0],
            vec![Panel { title: "p".into(), values: vec![vec![0.0; 3]; 2] }],
            "v",
        );
        plot.pistons_mm = Some(vec![[-3.0, 2.0], [-2.0, 4.0]]);
        let g = Geometry::new(Path::new("st.png"), &plot).unwrap();
        assert_eq!(g.x_range, (-4.0, 5.0));
        assert_eq!(g.scale, Scale { lo: -1.0, hi: 1.0 });
    }
}
