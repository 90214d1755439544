//! A frame with its tracked displacements drawn over it: a dot at each feature's position in
//! the first frame coloured by the displacement's length, and a short black line towards its
//! position in the next (the paper's Fig. 5, after PyTrx's plot).

use crate::colorbar::draw_colorbar;
use crate::colormap::Scale;
use crate::output::{finite_range, render_png, text, tick, titled, DrawResult, Root};
use crate::Error;
use plotters::prelude::*;
use std::path::Path;

/// Longest side of the drawn frame in pixels; larger frames are scaled down to it.
const MAX_FRAME_SIDE: u32 = 1200;
/// Room around the frame: left axis, right colour bar, title, bottom axis (pixels).
const LEFT: u32 = 80;
const RIGHT: u32 = 150;
const TOP: u32 = 50;
const BOTTOM: u32 = 60;

/// Draw the 8-bit grey `image` (`width` x `height`, row-major) with the displacements from
/// `p0[k]` to `p1[k]` (pixel (col, row), OpenCV convention) as a PNG at `path` (Fig. 5).
/// The figure is the frame's size (scaled down beyond 1200 px) plus room for axes and the
/// colour bar of displacement length in px per frame. Lines are magnified by a whole factor,
/// given in the title, when displacements are too short to see; pairs with an end outside
/// the frame or a non-finite length are left out.
pub fn vectors_figure(
    path: &Path,
    image: &[u8],
    width: u32,
    height: u32,
    p0: &[[f32; 2]],
    p1: &[[f32; 2]],
) -> Result<(), Error> {
    rods_figure(path, image, width, height, p0, p1, &[])
}

/// A rod's shadow outline in the figure: the capsule of axis `a`–`b` widened by `radius`, px.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outline {
    /// One end of the rod's projected axis, (col, row) px.
    pub a: [f32; 2],
    /// The other end of the projected axis, (col, row) px.
    pub b: [f32; 2],
    /// Half the shadow's width (the rod's projected radius), px.
    pub radius: f32,
}

/// As [`vectors_figure`] for tracked rods: `outlines[i]` (the rod at `p0[i]` in the first
/// frame) is drawn in the colour of displacement i, with the arrow of its centre.
pub fn rods_figure(
    path: &Path,
    image: &[u8],
    width: u32,
    height: u32,
    p0: &[[f32; 2]],
    p1: &[[f32; 2]],
    outlines: &[Outline],
) -> Result<(), Error> {
    if width == 0 || height == 0 || image.len() != width as usize * height as usize {
        return Err(Error::invalid(
            path,
            format!("image of {} bytes is not {width} x {height} 8-bit pixels", image.len()),
        ));
    }
    if p0.len() != p1.len() || !(outlines.is_empty() || outlines.len() == p0.len()) {
        return Err(Error::invalid(
            path,
            format!("{} start points, {} end points and {} outlines", p0.len(), p1.len(), outlines.len()),
        ));
    }
    let frame = Frame { pixels: image, width, height };
    let lengths: Vec<f64> = p0.iter().zip(p1).map(|(a, b)| f64::from((b[0] - a[0]).hypot(b[1] - a[1]))).collect();
    let (_, hi) = finite_range(lengths.iter().copied().chain([0.0])).unwrap_or((0.0, 1.0));
    let scale = Scale { lo: 0.0, hi: if hi > 0.0 { hi } else { 1.0 } };
    let s = (f64::from(MAX_FRAME_SIDE) / f64::from(width.max(height))).min(1.0);
    let size =
        ((f64::from(width) * s).round() as u32 + LEFT + RIGHT, (f64::from(height) * s).round() as u32 + TOP + BOTTOM);
    render_png(path, size, |root| draw(root, &frame, (p0, p1, outlines), &lengths, scale, s))
}

/// The background frame.
struct Frame<'a> {
    pixels: &'a [u8],
    width: u32,
    height: u32,
}

impl Frame<'_> {
    /// The frame resampled (nearest neighbour) to `w` x `h` RGB pixels, lightened so that the
    /// dark end of the colour map stays visible on shadows.
    fn background(&self, w: u32, h: u32) -> Vec<u8> {
        let mut out = Vec::with_capacity(w as usize * h as usize * 3);
        for py in 0..h {
            let row = ((u64::from(py) * u64::from(self.height)) / u64::from(h)) as usize;
            for px in 0..w {
                let col = ((u64::from(px) * u64::from(self.width)) / u64::from(w)) as usize;
                let v = self.pixels[row * self.width as usize + col];
                let g = (100.0 + 0.6 * f64::from(v)).round() as u8;
                out.extend_from_slice(&[g, g, g]);
            }
        }
        out
    }
}

/// Magnification of the drawn lines: the smallest whole factor that makes the 90th-percentile
/// displacement at least 12 figure pixels long, at most 20 (1 when displacements are large).
fn magnification(lengths: &[f64], s: f64) -> u32 {
    let mut finite: Vec<f64> = lengths.iter().copied().filter(|l| l.is_finite()).collect();
    if finite.is_empty() {
        return 1;
    }
    finite.sort_by(f64::total_cmp);
    let p90 = finite[(finite.len() - 1) * 9 / 10] * s;
    if p90 <= 0.0 {
        return 1;
    }
    (12.0 / p90).ceil().clamp(1.0, 20.0) as u32
}

/// Points of a capsule's outline: the two sides and semicircular caps, 12 steps per cap.
fn capsule_path(o: &Outline) -> Vec<[f32; 2]> {
    let (dx, dy) = (o.b[0] - o.a[0], o.b[1] - o.a[1]);
    let base = dy.atan2(dx);
    let mut pts = Vec::with_capacity(28);
    for (end, start) in [(o.b, base - std::f32::consts::FRAC_PI_2), (o.a, base + std::f32::consts::FRAC_PI_2)] {
        for k in 0..=12 {
            let t = start + std::f32::consts::PI * k as f32 / 12.0;
            pts.push([end[0] + o.radius * t.cos(), end[1] + o.radius * t.sin()]);
        }
    }
    pts.push(pts[0]);
    pts
}

/// Start points, end points and (optionally) rod outlines.
type Tracked<'a> = (&'a [[f32; 2]], &'a [[f32; 2]], &'a [Outline]);

fn draw(root: &Root, frame: &Frame, (p0, p1, outlines): Tracked, lengths: &[f64], scale: Scale, s: f64) -> DrawResult {
    let m = magnification(lengths, s);
    let what = if outlines.is_empty() { "tracked displacements" } else { "tracked rods" };
    let items = if outlines.is_empty() { "features" } else { "rods" };
    let title = match m {
        1 => format!("{what}: {} {items}", p0.len()),
        _ => format!("{what}: {} {items} (lines magnified ×{m})", p0.len()),
    };
    let body = titled(root, &title, 20.0)?;
    let (w, _) = body.dim_in_pixel();
    let (left, bar) = body.split_horizontally(w.saturating_sub(RIGHT));
    let (fw, fh) = (f64::from(frame.width), f64::from(frame.height));
    // Plot y is minus the image row, so that rows run downwards with round tick values.
    let mut chart = ChartBuilder::on(&left)
        .margin_right(10)
        .x_label_area_size(BOTTOM - 10)
        .y_label_area_size(LEFT - 10)
        .build_cartesian_2d(-0.5..fw - 0.5, -(fh - 0.5)..0.5)?;
    let at = |p: [f32; 2]| (f64::from(p[0]), -f64::from(p[1]));
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let (pw, ph) = ((xr.end - xr.start) as u32, (yr.end - yr.start) as u32);
    let background = BitMapElement::with_owned_buffer((-0.5, 0.5), (pw, ph), frame.background(pw, ph))
        .ok_or("background buffer has the wrong size")?;
    chart.draw_series(std::iter::once(background))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("column (px)")
        .y_desc("row (px)")
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(-*v))
        .label_style(text(14.0))
        .axis_desc_style(text(16.0))
        .draw()?;
    let inside =
        |p: [f32; 2]| (-0.5..=fw - 0.5).contains(&f64::from(p[0])) && (-0.5..=fh - 0.5).contains(&f64::from(p[1]));
    let visible = |i: &usize| lengths[*i].is_finite() && inside(p0[*i]) && inside(p1[*i]);
    chart.draw_series(
        (0..p0.len()).filter(visible).map(|i| Circle::new(at(p0[i]), 2, scale.colour(lengths[i]).filled())),
    )?;
    chart.draw_series(outlines.iter().enumerate().filter(|(i, _)| visible(i)).map(|(i, o)| {
        PathElement::new(
            capsule_path(o).into_iter().map(at).collect::<Vec<_>>(),
            scale.colour(lengths[i]).stroke_width(2),
        )
    }))?;
    let mf = f64::from(m);
    chart.draw_series((0..p0.len()).filter(visible).map(|i| {
        let (a, b) = (at(p0[i]), at(p1[i]));
        PathElement::new(vec![a, (a.0 + mf * (b.0 - a.0), a.1 + mf * (b.1 - a.1))], BLACK.stroke_width(1))
    }))?;
    draw_colorbar(&bar, scale, "displacement (px/frame)", yr)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn magnification_makes_typical_lines_visible() {
        assert_eq!(magnification(&[3.0; 10], 1.0), 4);
        assert_eq!(magnification(&[3.0; 10], 0.5), 8);
        assert_eq!(magnification(&[30.0, f64::NAN], 1.0), 1);
        assert_eq!(magnification(&[0.01; 5], 1.0), 20);
        assert_eq!(magnification(&[0.0, 0.0], 1.0), 1);
        assert_eq!(magnification(&[], 1.0), 1);
    }
}
