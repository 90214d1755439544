//! The vertical colour bar beside the space-time, vectors and heatmap figures.

use crate::colormap::Scale;
use crate::output::{text, tick, DrawResult, Root};
use plotters::prelude::*;
use std::ops::Range;

/// Width of the bar itself and of its tick labels and title, in pixels.
const BAR_W: u32 = 24;
const LABELS_W: u32 = 80;

/// Draw a vertical viridis bar spanning `scale` (its end cells exactly the ends of the map), ticks and `label` on its right, over the image
/// rows `rows` (those of the plot beside it).
pub(crate) fn draw_colorbar(area: &Root, scale: Scale, label: &str, rows: Range<i32>) -> DrawResult {
    let (w, _) = area.dim_in_pixel();
    let (_, own) = area.get_pixel_range();
    let top = (rows.start - own.start).max(0) as u32;
    let bottom = (own.end - rows.end).max(0) as u32;
    let mut chart = ChartBuilder::on(area)
        .margin_top(top)
        .margin_bottom(bottom)
        .margin_left(12)
        .margin_right(w.saturating_sub(12 + BAR_W + LABELS_W))
        .set_label_area_size(LabelAreaPosition::Right, LABELS_W)
        .build_cartesian_2d(0.0..1.0, scale.lo..scale.hi)?;
    const STEPS: usize = 256;
    let step = (scale.hi - scale.lo) / STEPS as f64;
    chart.draw_series((0..STEPS).map(|i| {
        let v0 = scale.lo + step * i as f64;
        let t = i as f64 / (STEPS - 1) as f64;
        Rectangle::new([(0.0, v0), (1.0, v0 + step)], scale.colour(scale.lo + t * (scale.hi - scale.lo)).filled())
    }))?;
    chart.draw_series(std::iter::once(Rectangle::new([(0.0, scale.lo), (1.0, scale.hi)], BLACK.stroke_width(1))))?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .disable_x_axis()
        .y_desc(label)
        .y_labels(8)
        .y_label_offset(8)
        .set_tick_mark_size(LabelAreaPosition::Right, 5)
        .y_label_formatter(&|v| tick(*v))
        .label_style(text(13.0))
        .axis_desc_style(text(15.0))
        .draw()?;
    Ok(())
}
