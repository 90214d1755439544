//! `vipgran camera FOOTAGE`: camera.toml from the footage itself — the pistons' inner faces
//! found in every frame and fitted with the drive's motion (docs/camera-from-footage.md),
//! the container's rows from the extent of the rods' shadows, and a figure of the faces
//! against time with the fit.

use anyhow::{bail, Context, Result};
use config::PistonMode;
use config::View;
use formats::{open_frames, read_gray, CameraFile, FrameSource, ViewCamera};
use pistons::{faces, fit_motion, shadow_rows, Drive, MotionFit};
use rayon::prelude::*;
use report::{profile_figure, Curve, ProfilePlot};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// frames.h5, a folder of frames (one view, or bottom/ and front/ sub-folders), or TIFF
    /// stacks (FOLDER/bottom.tif, front.tif, or one .tif).
    footage: PathBuf,
    /// Frames per second (default: the one stored in frames.h5).
    #[arg(long)]
    fps: Option<f64>,
    /// The mean gap between the pistons' inner faces, mm (sets the pixel scale)…
    #[arg(long, conflicts_with = "px_per_mm")]
    gap_mm: Option<f64>,
    /// …or the pixel scale, px/mm (sets the gap).
    #[arg(long)]
    px_per_mm: Option<f64>,
    /// Container width (y, rows of the bottom view), mm; default: from the rods' shadows.
    #[arg(long)]
    width_mm: Option<f64>,
    /// Container height (z, rows of the front view), mm; default: from the rods' shadows.
    #[arg(long)]
    height_mm: Option<f64>,
    /// Where to write camera.toml (the figure goes beside it, as <name>-fit.png).
    #[arg(short, long, default_value = "camera.toml")]
    output: PathBuf,
    /// Replace an existing output.
    #[arg(long)]
    force: bool,
    /// No progress bar.
    #[arg(short, long)]
    quiet: bool,
}

/// The views of footage without a camera: TIFF stacks (`bottom.tif`, `front.tif`, or one
/// `.tif` file as the bottom view), or an image folder's bottom/ and front/ sub-folders (or
/// the folder as the bottom view), with a provisional camera of the right image size.
fn provisional_camera(dir: &Path, fps: f64) -> Result<CameraFile> {
    let stacks: Vec<(View, PathBuf)> = if dir.is_file() {
        vec![(View::Bottom, dir.to_path_buf())]
    } else {
        View::ALL.into_iter().filter_map(|v| formats::stack_file(dir, v).map(|f| (v, f))).collect()
    };
    // A stack's first page, or a folder's first frame, gives the view's size.
    let firsts: Vec<(View, PathBuf)> = if !stacks.is_empty() {
        stacks
    } else {
        let subs: Vec<View> = View::ALL.into_iter().filter(|v| dir.join(v.name()).is_dir()).collect();
        let folders: Vec<(View, PathBuf)> = if subs.is_empty() {
            vec![(View::Bottom, dir.to_path_buf())]
        } else {
            subs.iter().map(|v| (*v, dir.join(v.name()))).collect()
        };
        folders
            .into_iter()
            .map(|(name, folder)| {
                let first = formats::list_images(&folder)?.into_iter().next();
                Ok((name, first.with_context(|| format!("{} holds no PNG/TIFF/BMP/JPEG frames", folder.display()))?))
            })
            .collect::<Result<_>>()?
    };
    let mut cam = CameraFile {
        fps,
        frequency_hz: None,
        phase_deg: None,
        gap_mm: 1.0,
        amplitude_mm: 0.0,
        mode: PistonMode::Mirror,
        width_mm: 1.0,
        height_mm: 1.0,
        bottom: None,
        front: None,
    };
    for (name, file) in firsts {
        let g = read_gray(&file)?;
        cam.set_view(
            name,
            ViewCamera { px_per_mm: 1.0, center_px: [0.0, 0.0], width_px: g.width, height_px: g.height },
        );
    }
    Ok(cam)
}

/// One view's faces and fit (the better drive first).
pub(crate) struct ViewFit {
    name: View,
    faces: Vec<[Option<f64>; 2]>,
    pub(crate) fits: [MotionFit; 2],
    /// Halfway between the pistons' level and the back-light, averaged over the frames.
    dark_level: f64,
    /// How a 16-bit recording's frames became the 8 bit the faces were found in.
    stretch: Option<formats::Stretch>,
}

/// The pistons' frequency from a fitted rate in cycles per frame: a rate within 0.2% (the
/// fit's accuracy on rendered footage) of a whole number P of frames per period is taken as
/// exactly fps / P (one frame per phase bin); any other stays as fitted, and the analysis
/// bins each frame by its phase into fps / f rounded bins (config::PhaseBins).
pub(crate) fn snapped_frequency(cycles_per_frame: f64, fps: f64) -> f64 {
    let per_period = (1.0 / cycles_per_frame).round();
    if per_period >= 1.0 && (per_period * cycles_per_frame - 1.0).abs() < 0.002 {
        return fps / per_period;
    }
    cycles_per_frame * fps
}

/// How the written frequency bins the frames, for the messages.
pub(crate) fn binning(fps: f64, frequency_hz: f64) -> String {
    match config::PhaseBins::for_rate(fps, frequency_hz) {
        Some(b) if b.is_whole() => format!("{} frames per period", b.bins),
        Some(b) => format!("{:.3} frames per period: {} phase bins of equal width", fps / frequency_hz, b.bins),
        None => format!("{:.3} frames per period: the drive is not resolved", fps / frequency_hz),
    }
}

/// A phase in degrees in (−180°, 180°].
pub(crate) fn degrees(phase_rad: f64) -> f64 {
    (phase_rad.to_degrees() + 180.0).rem_euclid(360.0) - 180.0
}

/// Finds the faces in every frame of `view` and fits the drive.
pub(crate) fn fit_view(source: &dyn FrameSource, view: View, quiet: bool) -> Result<ViewFit> {
    let n = source.len();
    let bar = pipeline::progress::bar(n as u64, "frames", quiet);
    bar.set_prefix(format!("pistons ({view})"));
    let stretch = formats::Stretch::of_source(source, view)?;
    let found: Vec<([Option<f64>; 2], f64)> = (0..n)
        .into_par_iter()
        .map(|k| {
            let f = source.read(view, k)?;
            let (faces, levels) =
                faces(&f.to_u8(stretch.as_ref()), f.width, f.height).map_err(|e| anyhow::anyhow!("frame {k}: {e}"))?;
            bar.inc(1);
            Ok(([faces.left, faces.right], 0.5 * (levels.piston[0].max(levels.piston[1]) + levels.background)))
        })
        .collect::<Result<_>>()?;
    bar.finish_and_clear();
    let faces: Vec<[Option<f64>; 2]> = found.iter().map(|f| f.0).collect();
    let fits = fit_motion(&faces).map_err(|e| anyhow::anyhow!("{} ({view}): {e}", source.name()))?;
    let dark_level = found.iter().map(|f| f.1).sum::<f64>() / n as f64;
    Ok(ViewFit { name: view, faces, fits, dark_level, stretch })
}

/// The container's rows in a view: where the rods' shadows fall over 200 sampled frames,
/// between the faces' innermost places.
fn container_rows(source: &dyn FrameSource, vf: &ViewFit, width: usize) -> Result<Option<[usize; 2]>> {
    let left = vf.faces.iter().filter_map(|f| f[0]).fold(f64::MIN, f64::max);
    let right = vf.faces.iter().filter_map(|f| f[1]).fold(f64::MAX, f64::min);
    let cols = [(left + 3.0).max(0.0) as usize, (right - 3.0).clamp(0.0, width as f64) as usize];
    if cols[0] >= cols[1] {
        return Ok(None);
    }
    let n = source.len();
    let sample: Vec<Vec<u8>> = (0..n)
        .step_by((n / 200).max(1))
        .map(|k| source.read(vf.name, k).map(|f| f.to_u8(vf.stretch.as_ref()).into_owned()))
        .collect::<formats::Result<_>>()?;
    Ok(shadow_rows(sample.iter().map(|v| v.as_slice()), width, cols, vf.dark_level))
}

pub(crate) fn drive_name(d: Drive) -> &'static str {
    match d {
        Drive::Mirror => "mirror",
        Drive::Parallel => "parallel",
    }
}

/// The first view's faces (markers, every other frame of up to 3 periods) and the fitted
/// motion (lines).
fn figure(path: &Path, vf: &ViewFit, fps: f64) -> Result<()> {
    let title = format!("Piston faces found in the {} view, and the fitted drive", vf.name);
    let mut plot = ProfilePlot::new(title, "time (ms)", "column (px)");
    let f = &vf.fits[0];
    let shown = ((3.0 / f.cycles_per_frame).ceil() as usize).min(vf.faces.len());
    let t: Vec<f64> = (0..shown).map(|k| 1e3 * k as f64 / fps).collect();
    for (side, label) in [(0, "left"), (1, "right")] {
        let every: Vec<usize> = (0..shown).step_by(2).collect();
        let y: Vec<f64> = every.iter().map(|&k| vf.faces[k][side].unwrap_or(f64::NAN)).collect();
        let tk: Vec<f64> = every.iter().map(|&k| t[k]).collect();
        plot.curves.push(Curve::markers(format!("{label} face, {}", vf.name), tk, y, None, side));
        let sign = if side == 0 { -1.0 } else { 1.0 };
        let moving = if f.drive == Drive::Mirror { sign } else { 1.0 };
        let model: Vec<f64> = (0..shown)
            .map(|k| {
                let g = f.amplitude_px * (2.0 * PI * f.cycles_per_frame * k as f64 + f.phase_rad).cos();
                f.centre_px + sign * 0.5 * f.gap_px + moving * g
            })
            .collect();
        plot.curves.push(Curve::line(format!("{label} face, {}, fit", vf.name), t.clone(), model, side));
    }
    profile_figure(path, &plot)?;
    Ok(())
}

pub fn run(a: Args) -> Result<()> {
    if a.output.exists() && !a.force {
        bail!("{} exists: give --force to replace it, or another -o", a.output.display());
    }
    let source: Box<dyn FrameSource> = if a.footage.is_dir() || formats::is_stack_file(&a.footage) {
        let Some(fps) = a.fps else {
            bail!("give the frame rate with --fps (image folders and TIFF stacks do not record it)")
        };
        match open_frames(&a.footage, None) {
            Ok(s) => s,
            Err(_) => formats::open_footage(&a.footage, Some(provisional_camera(&a.footage, fps)?))?,
        }
    } else {
        open_frames(&a.footage, None)?
    };
    let fps = a.fps.unwrap_or(source.camera().fps);
    if !(fps.is_finite() && fps > 0.0) {
        bail!("--fps must be a positive number, got {fps}");
    }
    if a.gap_mm.is_none() && a.px_per_mm.is_none() {
        bail!("give the pistons' mean gap (--gap-mm) or the pixel scale (--px-per-mm): the footage shows only pixels");
    }
    let views: Vec<ViewFit> =
        source.views().into_iter().map(|v| fit_view(source.as_ref(), v, a.quiet)).collect::<Result<_>>()?;
    let main = &views[0].fits[0];
    let ppm0 = a.px_per_mm.unwrap_or_else(|| main.gap_px / a.gap_mm.unwrap_or(1.0));
    let gap_mm = a.gap_mm.unwrap_or(main.gap_px / ppm0);
    let fitted_hz = main.cycles_per_frame * fps;
    let frequency_hz = snapped_frequency(main.cycles_per_frame, fps);
    let phase_deg = degrees(main.phase_rad);
    let mut cam = CameraFile {
        fps,
        frequency_hz: Some(frequency_hz),
        phase_deg: Some(phase_deg),
        gap_mm,
        amplitude_mm: main.amplitude_px / ppm0,
        mode: if main.drive == Drive::Mirror { PistonMode::Mirror } else { PistonMode::Parallel },
        width_mm: a.width_mm.unwrap_or(30.0),
        height_mm: a.height_mm.unwrap_or(30.0),
        bottom: None,
        front: None,
    };
    for vf in &views {
        let f = &vf.fits[0];
        let size = source.camera().view(vf.name).map(|v| [v.width_px, v.height_px]).expect("a view of the footage");
        let rows = container_rows(source.as_ref(), vf, size[0])?;
        // Each view's scale from its own gap (the gap is the same box seen by both).
        let ppm = if a.px_per_mm.is_some() { ppm0 } else { f.gap_px / gap_mm };
        let row = rows.map_or((size[1] as f64 - 1.0) / 2.0, |r| 0.5 * (r[0] + r[1]) as f64);
        let extent = rows.map(|r| (r[1] - r[0] + 1) as f64 / ppm);
        match vf.name {
            View::Bottom => cam.width_mm = a.width_mm.or(extent).unwrap_or(30.0),
            View::Front => cam.height_mm = a.height_mm.or(extent).unwrap_or(30.0),
        }
        let v = ViewCamera { px_per_mm: ppm, center_px: [f.centre_px, row], width_px: size[0], height_px: size[1] };
        cam.set_view(vf.name, v);
        let other = &vf.fits[1];
        eprintln!(
            "{}: {} drive fits the faces to {:.3} px rms ({} drive: {:.3} px), {} faces in {} frames: {:.5} Hz, \
             phase {:.2}° at the first frame, amplitude {:.3} mm, gap {:.3} mm at {:.3} px/mm, centre column {:.2}, \
             container rows {}",
            vf.name,
            drive_name(f.drive),
            f.residual_px,
            drive_name(other.drive),
            other.residual_px,
            f.faces,
            vf.faces.len(),
            f.cycles_per_frame * fps,
            degrees(f.phase_rad),
            f.amplitude_px / ppm,
            f.gap_px / ppm,
            ppm,
            f.centre_px,
            rows.map_or("not found (image centre taken)".to_string(), |r| format!(
                "{}..={} ({:.2} mm)",
                r[0],
                r[1],
                (r[1] - r[0] + 1) as f64 / ppm
            )),
        );
    }
    eprintln!(
        "written: {frequency_hz:.4} Hz ({}; fitted {fitted_hz:.5} Hz), phase {phase_deg:.2}°, {} drive",
        binning(fps, frequency_hz),
        drive_name(main.drive)
    );
    cam.save(&a.output)?;
    let stem = a.output.file_stem().and_then(|s| s.to_str()).unwrap_or("camera");
    let fig = a.output.with_file_name(format!("{stem}-fit.png"));
    figure(&fig, &views[0], fps)?;
    eprintln!("wrote {} and {}", a.output.display(), fig.display());
    Ok(())
}
