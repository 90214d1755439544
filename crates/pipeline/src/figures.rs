//! The last stage of `vipgran run`: figures (the paper's Figs. 3–6 and 8) from profiles.h5,
//! metrics.json (errors against truth, stage times, parameters, versions) and report.html.

use crate::run_folder::{RunOptions, RunPaths, StageTimes};
use anyhow::{Context, Result};
use config::paper_phase;
use config::{Config, View};
use formats::{read_profiles, Profiles};
use report::{Curve, Figure, Panel, ProfilePlot, Report, Section, SpaceTimePlot, Table};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// sqrt(Σ (a − t)²) / sqrt(Σ t²) over the slices where both are finite.
pub fn relative_l2(a: &[f64], truth: &[f64]) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for (x, t) in a.iter().zip(truth) {
        if x.is_finite() && t.is_finite() {
            num += (x - t) * (x - t);
            den += t * t;
        }
    }
    if den > 0.0 {
        (num / den).sqrt()
    } else {
        f64::NAN
    }
}

/// Σ |a − t| dx (density's L1); NaN for a phase never observed, which the means skip.
fn l1(a: &[f64], t: &[f64], dx: &[f64]) -> f64 {
    density::l1_distance(a, t, dx).unwrap_or(f64::NAN)
}

fn mean_finite(v: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = v.filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

fn rounded(v: f64, digits: i32) -> Value {
    if v.is_finite() {
        let s = 10f64.powi(digits);
        json!((v * s).round() / s)
    } else {
        Value::Null
    }
}

/// The density profiles that metrics.json scores against the truth.
const DENSITY_PROFILES: [&str; 5] = [
    "bottom/density_overlap",
    "bottom/density_linear",
    "front/density_overlap",
    "front/density_linear",
    "both/density",
];

/// Density and velocity errors against truth.
fn accuracy(p: &Profiles, fpp: usize) -> Result<Value> {
    let edges = p.edges_mm()?;
    let dx: Vec<f64> = edges.windows(2).map(|w| w[1] - w[0]).collect();
    let truth = p.matrix("truth/density")?;
    let f45 = paper_phase(45, fpp);
    let mut density = serde_json::Map::new();
    for name in DENSITY_PROFILES {
        let m = p.matrix(name)?;
        density.insert(
            name.replace('/', "_"),
            json!({
                "l1_frame45": rounded(l1(&m[f45], &truth[f45], &dx), 4),
                "l1_mean_over_phases": rounded(mean_finite(m.iter().zip(&truth).map(|(a, t)| l1(a, t, &dx))), 4),
            }),
        );
    }
    let compared: Vec<&str> = ["sparse", "rods"].into_iter().filter(|m| p.has(&format!("{m}/et"))).collect();
    let mut velocity = velocity_accuracy(p, "", fpp, compared.is_empty())?;
    for method in compared {
        velocity.insert(method.into(), Value::Object(velocity_accuracy(p, &format!("{method}/"), fpp, true)?));
    }
    Ok(json!({ "density": density, "velocity": velocity }))
}

/// What the report's velocity section says about its methods.
fn velocity_text(cfg: &Config) -> String {
    let measures = "Relative L2 error of E_T against truth and the part of it that sampling noise alone gives (et_sampling_l2_*: each component's spread across periods over √periods; the rest is bias), mean ratio of each component to its truth, in-plane ⟨ω²⟩ against its truth (rods), and the share of the rods measured per slice (coverage).";
    if cfg.velocity.compare_modes {
        format!("Two methods on the same frames: the paper's sparse feature tracking (Shi-Tomasi corners, pyramidal Lucas-Kanade, forward-backward check; `sparse.*`) and rod-level tracking (capsules fitted to the shadows, velocities of the rods' centres; `rods.*`). Unprefixed rows are the configured `[velocity] mode`. {measures}")
    } else {
        format!("{} (`[velocity] mode = \"{}\"`; `compare_modes = true` also runs the other of sparse and rods and compares both). {measures}", capitalised(method_name(cfg.velocity.mode)), cfg.velocity.mode.name())
    }
}

/// How the figures name a velocity mode.
fn method_name(mode: config::TrackMode) -> &'static str {
    match mode {
        config::TrackMode::Sparse => "feature tracking",
        config::TrackMode::Dense => "window correlation",
        config::TrackMode::Rods => "rod tracking",
    }
}

/// Piston inner faces (mm) per phase bin.
pub fn pistons_mm(g: &config::Geometry, fps: f64, bins: impl Into<config::PhaseBins>) -> Vec<[f64; 2]> {
    let bins = bins.into();
    (0..bins.bins).map(|b| g.pistons(bins.time_of(b, fps)).0.map(|x| x * 1e3)).collect()
}

fn figure(path: &Path, caption: &str) -> Figure {
    Figure { path: path.to_path_buf(), caption: caption.to_string() }
}

/// Start and end points of displacements, pixels.
type Segments = (Vec<[f32; 2]>, Vec<[f32; 2]>);

/// Reads the sample tracks CSV written by the analysis.
fn sample_tracks(path: &Path) -> Result<Segments> {
    let rows = csv_rows(path, 4)?;
    Ok((rows.iter().map(|v| [v[0], v[1]]).collect(), rows.iter().map(|v| [v[2], v[3]]).collect()))
}

/// The numbers of a CSV file with a header line, at least `columns` per row.
fn csv_rows(path: &Path, columns: usize) -> Result<Vec<Vec<f32>>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    text.lines()
        .enumerate()
        .skip(1)
        .map(|(i, line)| {
            let v: Vec<f32> = line
                .split(',')
                .map(|s| s.parse())
                .collect::<Result<_, _>>()
                .with_context(|| format!("{}:{}", path.display(), i + 1))?;
            anyhow::ensure!(v.len() >= columns, "{}:{}: expected {columns} columns", path.display(), i + 1);
            Ok(v)
        })
        .collect()
}

/// The sample pair's rod links written by the rods analysis: centres at both frames and
/// the outline at the first, for a rod radius of `radius` px.
fn sample_rods(path: &Path, radius: f32) -> Result<(Segments, Vec<report::Outline>)> {
    let rows = csv_rows(path, 8)?;
    let outline = |v: &Vec<f32>| {
        let (c, s) = (v[2].cos() * v[3], v[2].sin() * v[3]);
        report::Outline { a: [v[0] - c, v[1] - s], b: [v[0] + c, v[1] + s], radius }
    };
    Ok((
        (rows.iter().map(|v| [v[0], v[1]]).collect(), rows.iter().map(|v| [v[4], v[5]]).collect()),
        rows.iter().map(outline).collect(),
    ))
}

/// E_T's sampling variance per (phase, slice): each component's spread across periods of
/// its per-period means, squared over the periods observed, summed as E_T sums the
/// components (⟨Vx²⟩ the mean of the views). None when the profiles lack the spreads.
fn et_sampling_variance(p: &Profiles, prefix: &str) -> Option<Vec<Vec<f64>>> {
    let variance = |view: View, name: &str| -> Option<Vec<Vec<f64>>> {
        let std = p.matrix(&format!("{prefix}{view}/{name}_std")).ok()?;
        let periods = p.matrix(&format!("{prefix}{view}/periods_observed")).ok()?;
        Some(std.iter().zip(&periods).map(|(s, n)| s.iter().zip(n).map(|(s, n)| s * s / n).collect()).collect())
    };
    let of_views = |name: &str| View::ALL.iter().map(|&view| variance(view, name)).collect::<Option<Vec<_>>>();
    let (x, perp) = (of_views("v2_x")?, of_views("v2_perp")?);
    let views = x.len() as f64;
    Some(
        (0..x[0].len())
            .map(|k| {
                (0..x[0][k].len())
                    .map(|j| {
                        x.iter().map(|v| v[k][j]).sum::<f64>() / (views * views)
                            + perp.iter().map(|v| v[k][j]).sum::<f64>()
                    })
                    .collect()
            })
            .collect(),
    )
}

/// Mean over bins of `a / truth` where both are finite and the truth exceeds 1% of its mean
/// over the bins (a bin where the truth is nearly zero says nothing about a ratio).
fn mean_ratio(a: &[Vec<f64>], truth: &[Vec<f64>]) -> f64 {
    let floor = 0.01 * mean_finite(truth.iter().flatten().copied());
    mean_finite(a.iter().flatten().zip(truth.iter().flatten()).map(|(a, t)| if *t > floor { a / t } else { f64::NAN }))
}

/// E_T errors at frames 15, 35, 55 and over all phases of the profiles under `prefix` ("" for
/// the configured mode), and with `components` each component's mean ratio to the truth and,
/// for rods, ⟨ω²⟩ against its truth and the coverage (the unprefixed profiles get them unless
/// both modes are compared, whose prefixed groups then carry them).
fn velocity_accuracy(
    p: &Profiles,
    prefix: &str,
    fpp: usize,
    components: bool,
) -> Result<serde_json::Map<String, Value>> {
    let et = p.matrix(&format!("{prefix}et"))?;
    let et_truth = crate::truth::truth_et(p)?;
    let mut v = serde_json::Map::new();
    for n in [15, 35, 55] {
        let k = paper_phase(n, fpp);
        v.insert(format!("et_relative_l2_frame{n}"), rounded(relative_l2(&et[k], &et_truth[k]), 4));
    }
    v.insert(
        "et_relative_l2_mean_over_phases".into(),
        rounded(mean_finite(et.iter().zip(&et_truth).map(|(a, t)| relative_l2(a, t))), 4),
    );
    if let Some(var) = et_sampling_variance(p, prefix) {
        // the error a measurement off the truth by one standard error in every slice would have
        let sampling = |k: usize| {
            let off: Vec<f64> = (var[k].iter().zip(&et[k]).zip(&et_truth[k]))
                .map(|((v, a), t)| if a.is_finite() { t + v.sqrt() } else { f64::NAN })
                .collect();
            relative_l2(&off, &et_truth[k])
        };
        for n in [15, 35, 55] {
            v.insert(format!("et_sampling_l2_frame{n}"), rounded(sampling(paper_phase(n, fpp)), 4));
        }
        v.insert("et_sampling_l2_mean_over_phases".into(), rounded(mean_finite((0..et.len()).map(sampling)), 4));
    }
    if !components {
        return Ok(v);
    }
    for (name, view, truth) in [
        ("v2_x_bottom_ratio", "bottom/v2_x", "truth/v2_x"),
        ("v2_x_front_ratio", "front/v2_x", "truth/v2_x"),
        ("v2_y_bottom_ratio", "bottom/v2_perp", "truth/v2_y"),
        ("v2_z_front_ratio", "front/v2_perp", "truth/v2_z"),
        ("omega2_bottom_ratio", "bottom/omega2", "truth/omega2_bottom"),
        ("omega2_front_ratio", "front/omega2", "truth/omega2_front"),
    ] {
        if let (Ok(a), Ok(t)) = (p.matrix(&format!("{prefix}{view}")), p.matrix(truth)) {
            v.insert(name.into(), rounded(mean_ratio(&a, &t), 3));
        }
    }
    for view in View::ALL {
        if let Ok(c) = p.matrix(&format!("{prefix}{view}/coverage")) {
            let slices = c.first().map_or(0, |r| r.len());
            let per_slice: Vec<f64> = (0..slices).map(|j| mean_finite(c.iter().map(|r| r[j]))).collect();
            v.insert(format!("coverage_{view}_mean"), rounded(mean_finite(per_slice.iter().copied()), 3));
            v.insert(
                format!("coverage_{view}_min_slice"),
                rounded(per_slice.iter().copied().filter(|x| x.is_finite()).fold(f64::INFINITY, f64::min), 3),
            );
        }
    }
    Ok(v)
}

/// [P][S] values of a profile.
pub type Matrix = Vec<Vec<f64>>;

/// Density profiles for the figures: per view (name, density, std) [P][S], the views'
/// average, and the truth (centres, spread) when known.
pub struct DensityFigureData {
    /// Slice centres, mm.
    pub x: Vec<f64>,
    /// Per view: the view, its density and the density's standard deviation [P][S].
    pub views: Vec<(View, Matrix, Matrix)>,
    /// The views' average [P][S], when both views are present.
    pub both: Option<Vec<Vec<f64>>>,
    /// The truth from rod centres and with rods spread over their shadow [P][S].
    pub truth: Option<(Matrix, Matrix)>,
}

/// The density figures: profiles at frame 45 of 60 with error bars against the truth (paper
/// Fig. 3) and space-time maps, truth | synthetic when the truth is known (Fig. 4).
pub fn density_figures(dir: &Path, d: &DensityFigureData, pistons_mm: &[[f64; 2]], fpp: usize) -> Result<Vec<Figure>> {
    // frame 45 of 60, or the first phase observed when a short recording never reached it
    let has = |k: usize| d.views[0].1[k].iter().any(|v| v.is_finite());
    let f45 = Some(paper_phase(45, fpp)).filter(|&k| has(k)).or_else(|| (0..fpp).find(|&k| has(k))).unwrap_or(0);
    let mut plot = ProfilePlot::new(format!("Density at frame {f45} of {fpp}"), "x (mm)", "ρ (1/mm)");
    for (i, (view, m, s)) in d.views.iter().enumerate() {
        plot.curves.push(Curve::markers(
            format!("{view} view"),
            d.x.clone(),
            m[f45].clone(),
            Some(s[f45].clone()),
            i + 1,
        ));
    }
    if let Some(b) = &d.both {
        plot.curves.push(Curve::markers("both views", d.x.clone(), b[f45].clone(), None, 3));
    }
    if let Some((c, s)) = &d.truth {
        plot.curves.push(Curve::line("ground truth (centres)", d.x.clone(), c[f45].clone(), 0));
        plot.curves.push(Curve::line("ground truth (spread)", d.x.clone(), s[f45].clone(), 4));
    }
    let profile = dir.join("density_profile.png");
    report::profile_figure(&profile, &plot)?;
    let measured = d.both.clone().unwrap_or_else(|| d.views[0].1.clone());
    let mut panels = Vec::new();
    if let Some((c, _)) = &d.truth {
        panels.push(Panel { title: "ground truth".into(), values: c.clone() });
    }
    panels.push(Panel { title: "shadow density".into(), values: measured });
    let mut st = SpaceTimePlot::new("Density space-time map", d.x.clone(), panels, "ρ (1/mm)");
    st.pistons_mm = Some(pistons_mm.to_vec());
    let maps = dir.join("density_space_time.png");
    report::space_time_figure(&maps, &st)?;
    Ok(vec![
        figure(&profile, "Normalised density profiles from the shadow analysis, error bars the std across periods, with the ground truth when known (paper Fig. 3)."),
        figure(&maps, "Density over two periods (paper Fig. 4)."),
    ])
}

/// The E_T figures: profiles at frames 15, 35, 55 (paper Fig. 6) and space-time maps
/// truth | reconstruction (Fig. 8), from [P][S] matrices of `mode`'s profiles; `pistons_mm`
/// per phase bin.
pub fn et_figures(
    dir: &Path,
    mode: config::TrackMode,
    x: &[f64],
    et: &[Vec<f64>],
    et_truth: Option<&[Vec<f64>]>,
    pistons_mm: &[[f64; 2]],
    fpp: usize,
) -> Result<Vec<Figure>> {
    let mut plot = ProfilePlot::new("Mean squared velocity E_T", "x (mm)", "E_T ((cm/s)²)");
    for (i, n) in [15, 35, 55].into_iter().enumerate() {
        let k = paper_phase(n, fpp);
        if !et[k].iter().any(|v| v.is_finite()) {
            continue; // a short recording may not reach this phase
        }
        if let Some(t) = et_truth {
            plot.curves.push(Curve::line(format!("frame {k}, truth"), x.to_vec(), t[k].clone(), i + 1));
        }
        plot.curves.push(Curve::markers(format!("frame {k}, tracked"), x.to_vec(), et[k].clone(), None, i + 1));
    }
    let profiles = dir.join("et_profiles.png");
    let mut figures = Vec::new();
    if !plot.curves.is_empty() {
        report::profile_figure(&profiles, &plot)?;
        figures.push(figure(
            &profiles,
            &format!(
                "E_T = ⟨Vx²⟩ + ⟨Vy²⟩ + ⟨Vz²⟩ from {}, with the truth as lines when known (paper Fig. 6).",
                method_name(mode)
            ),
        ));
    }
    let mut panels = Vec::new();
    if let Some(t) = et_truth {
        panels.push(Panel { title: "ground truth".into(), values: t.to_vec() });
    }
    panels.push(Panel { title: method_name(mode).into(), values: et.to_vec() });
    let mut st = SpaceTimePlot::new("E_T space-time map", x.to_vec(), panels, "E_T ((cm/s)²)");
    st.pistons_mm = Some(pistons_mm.to_vec());
    let maps = dir.join("et_space_time.png");
    report::space_time_figure(&maps, &st)?;
    figures.push(figure(&maps, "E_T over two periods (paper Fig. 8)."));
    Ok(figures)
}

/// Writes every figure, metrics.json and report.html; returns the metrics.
pub fn write_figures_and_report(
    cfg: &Config,
    paths: &RunPaths,
    times: &mut StageTimes,
    started: Instant,
    opt: &RunOptions,
) -> Result<Value> {
    let p = read_profiles(&paths.profiles)?;
    let fpp = p.frames_per_period()?;
    let x = p.x_mm()?;
    let fig = |name: &str| -> PathBuf { paths.figures.join(name) };
    let mut figures: Vec<(String, Figure)> = Vec::new();

    let views: Vec<(View, Matrix, Matrix)> = View::ALL
        .into_iter()
        .map(|v| Ok((v, p.matrix(&format!("{v}/density"))?, p.matrix(&format!("{v}/density_std"))?)))
        .collect::<Result<_>>()?;
    let data = DensityFigureData {
        x: x.clone(),
        views,
        both: Some(p.matrix("both/density")?),
        truth: Some((p.matrix("truth/density")?, p.matrix("truth/density_spread")?)),
    };
    for f in density_figures(&paths.figures, &data, &pistons_mm(&cfg.geometry(), cfg.run.fps, fpp), fpp)? {
        figures.push(("density".into(), f));
    }
    let f45 = paper_phase(45, fpp);

    for f in et_figures(
        &paths.figures,
        cfg.velocity.mode,
        &x,
        &p.matrix("et")?,
        Some(&crate::truth::truth_et(&p)?),
        &pistons_mm(&cfg.geometry(), cfg.run.fps, fpp),
        fpp,
    )? {
        figures.push(("velocity".into(), f));
    }

    if p.has("sparse/et") && p.has("rods/et") {
        let path = fig("et_methods.png");
        et_methods_figure(&path, &p, &x, fpp)?;
        figures.push(("velocity".into(), figure(&path, "E_T at frames 15, 35, 55 of 60: the paper's sparse feature tracking and rod-level tracking against the truth.")));
    }

    // Fig. 5: tracked displacements over the sample frame.
    // (Not in the rods mode alone, which tracks no features.)
    let sample = paths.dir.join("sample-bottom.png");
    let tracks_csv = paths.dir.join("sample-bottom-tracks.csv");
    if sample.exists() && tracks_csv.exists() {
        let img = image::open(&sample).with_context(|| format!("cannot read {}", sample.display()))?.to_luma8();
        let (p0, p1) = sample_tracks(&tracks_csv)?;
        let path = fig("displacements.png");
        report::vectors_figure(&path, img.as_raw(), img.width(), img.height(), &p0, &p1)?;
        figures.push((
            "velocity".into(),
            figure(&path, &format!("Feature displacements from frame {f45} to the next, bottom view (paper Fig. 5).")),
        ));
    }

    let rods_csv = paths.dir.join("sample-bottom-rods.csv");
    if sample.exists() && rods_csv.exists() {
        let img = image::open(&sample).with_context(|| format!("cannot read {}", sample.display()))?.to_luma8();
        let radius = 0.5 * cfg.particles.diameter_mm * cfg.camera.bottom.px_per_mm;
        let ((p0, p1), outlines) = sample_rods(&rods_csv, radius as f32)?;
        let path = fig("rods.png");
        report::rods_figure(&path, img.as_raw(), img.width(), img.height(), &p0, &p1, &outlines)?;
        figures.push((
            "velocity".into(),
            figure(&path, &format!("Rods tracked from frame {f45} to the next, bottom view: fitted shadow outlines coloured by the centre's displacement, with its arrow.")),
        ));
    }

    let heatmap = paths.figures.join("calibration_heatmap.png");
    if opt.calibrate && heatmap.exists() {
        figures.push(("velocity".into(), figure(&heatmap, "Calibration: mean relative L2 error of E_T at frames 15, 35, 55 over window size x backtracking threshold; the best cell outlined (paper: 30 px, 10 px).")));
    }

    let acc = accuracy(&p, fpp)?;
    let energy = json!({
        "truth_translational_j": p.number("truth_translational_energy_j").unwrap_or(f64::NAN),
        "truth_rotational_j": p.number("truth_rotational_energy_j").unwrap_or(f64::NAN),
        "truth_rotational_share": rounded(
            p.number("truth_rotational_energy_j").unwrap_or(f64::NAN)
                / (p.number("truth_translational_energy_j").unwrap_or(f64::NAN) + p.number("truth_rotational_energy_j").unwrap_or(f64::NAN)),
            4
        ),
    });
    times.stages.push(("figures + report".into(), started.elapsed().as_secs_f64(), false));
    let stages: Vec<Value> =
        times.stages.iter().map(|(n, s, r)| json!({"stage": n, "seconds": rounded(*s, 2), "reused": r})).collect();
    let metrics = json!({
        "software": formats::SOFTWARE,
        "frames": p.number("frames").unwrap_or(f64::NAN),
        "frames_per_period": fpp,
        "particles": cfg.particles.count,
        "accuracy": acc,
        "kinetic_energy_per_rod": energy,
        "stages": stages,
        "tracked_pairs": p.number("tracked_pairs").unwrap_or(f64::NAN),
        "tracked_features": p.number("tracked_features").unwrap_or(f64::NAN),
        "parameters": {
            "density": serde_json::to_value(&cfg.density)?,
            "velocity": serde_json::to_value(&cfg.velocity)?,
            "camera": serde_json::to_value(&cfg.camera)?,
        },
        "config_toml": cfg.to_toml(),
    });
    formats::write_then_rename(&paths.metrics, serde_json::to_string_pretty(&metrics)?.as_bytes())?;
    write_report(cfg, paths, &metrics, figures)?;
    Ok(metrics)
}

fn write_report(cfg: &Config, paths: &RunPaths, m: &Value, figures: Vec<(String, Figure)>) -> Result<()> {
    let of = |s: &str| figures.iter().filter(|(k, _)| k == s).map(|(_, f)| f.clone()).collect::<Vec<_>>();
    let cell = |v: &Value| match v {
        Value::Number(n) => n.to_string(),
        Value::Null => "–".into(),
        o => o.to_string(),
    };
    let dens = &m["accuracy"]["density"];
    let density_rows = dens
        .as_object()
        .map(|o| {
            o.iter().map(|(k, v)| vec![k.clone(), cell(&v["l1_frame45"]), cell(&v["l1_mean_over_phases"])]).collect()
        })
        .unwrap_or_default();
    let vel = &m["accuracy"]["velocity"];
    let mut velocity_rows = Vec::new();
    for (k, v) in vel.as_object().into_iter().flatten() {
        match v.as_object() {
            Some(inner) => velocity_rows.extend(inner.iter().map(|(j, w)| vec![format!("{k}.{j}"), cell(w)])),
            None => velocity_rows.push(vec![k.clone(), cell(v)]),
        }
    }
    let stage_rows = m["stages"]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|s| vec![cell(&s["stage"]).trim_matches('"').to_string(), cell(&s["seconds"]), cell(&s["reused"])])
                .collect()
        })
        .unwrap_or_default();
    let mut section = String::new();
    let mut params: Vec<Vec<String>> = Vec::new();
    for line in cfg.to_toml().lines() {
        if let Some(name) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            section = format!("{}.", name.trim_matches(|c| c == '['));
        } else if let Some((k, v)) = line.split_once('=') {
            params.push(vec![format!("{section}{}", k.trim()), v.trim().to_string()]);
        }
    }
    let table = |caption: &str, header: &[&str], rows: Vec<Vec<String>>| Table {
        caption: caption.into(),
        header: header.iter().map(|s| s.to_string()).collect(),
        rows,
        links: Vec::new(),
    };
    let rep = Report {
        title: format!("vipgran run: {} rods of {} mm", cfg.particles.count, cfg.particles.length_mm),
        intro: format!(
            "Simulated {} frames at {} fps ({} rods, {} mm x {} mm, seed {}), rendered as the bottom and front cameras see them, \
             analysed as real footage would be, and compared with the simulation's ground truth. Software: {}.",
            cfg.run.frames, cfg.run.fps, cfg.particles.count, cfg.particles.length_mm, cfg.particles.diameter_mm, cfg.seed, formats::SOFTWARE
        ),
        sections: vec![
            Section {
                heading: "Density profiles".into(),
                text: "Shadow density: Otsu threshold (or fixed), slices of d' px, overlap-aware and linear estimators; L1 distance to the ground-truth profile (1 = disjoint).".into(),
                figures: of("density"),
                tables: vec![table("L1 distance to ground truth", &["profile", "frame 45", "mean over phases"], density_rows)],
            },
            Section {
                heading: "Velocity profiles".into(),
                text: velocity_text(cfg),
                figures: of("velocity"),
                tables: vec![table("Velocity accuracy", &["metric", "value"], velocity_rows)],
            },
            Section {
                heading: "Run".into(),
                text: String::new(),
                figures: Vec::new(),
                tables: vec![table("Stage times (s)", &["stage", "seconds", "reused"], stage_rows), table("Configuration", &["key", "value"], params)],
            },
        ],
    };
    report::write_report_html(&paths.report, &rep)?;
    Ok(())
}

/// E_T profiles of both methods and the truth at frames 15, 35, 55.
fn et_methods_figure(path: &Path, p: &Profiles, x: &[f64], fpp: usize) -> Result<()> {
    let (sparse, rods, truth) = (p.matrix("sparse/et")?, p.matrix("rods/et")?, crate::truth::truth_et(p)?);
    let mut plot = ProfilePlot::new("E_T: feature tracking and rod tracking", "x (mm)", "E_T ((cm/s)²)");
    for (i, n) in [15, 35, 55].into_iter().enumerate() {
        let k = paper_phase(n, fpp);
        if !truth[k].iter().any(|v| v.is_finite()) {
            continue;
        }
        plot.curves.push(Curve::line(format!("frame {k}, truth"), x.to_vec(), truth[k].clone(), i + 1));
        plot.curves.push(Curve::markers(format!("frame {k}, sparse"), x.to_vec(), sparse[k].clone(), None, i + 1));
        plot.curves.push(Curve::markers(format!("frame {k}, rods"), x.to_vec(), rods[k].clone(), None, i + 4));
    }
    report::profile_figure(path, &plot)?;
    Ok(())
}

fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    c.next().map(|f| f.to_uppercase().chain(c).collect()).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One phase, three slices: E_T 11 against a true 10, each view's ⟨Vx²⟩ spread 2 and
    /// ⟨V⊥²⟩ spread 4 over 4 periods; the third slice was not measured.
    fn profiles() -> Profiles {
        let row = |v: [f64; 3]| (vec![1, 3], v.to_vec());
        let mut arrays = std::collections::BTreeMap::new();
        arrays.insert("et".into(), row([11.0, 11.0, f64::NAN]));
        for (axis, t) in [("x", 2.0), ("y", 4.0), ("z", 4.0)] {
            arrays.insert(format!("truth/v2_{axis}"), row([t; 3]));
        }
        for view in View::ALL {
            arrays.insert(format!("{view}/v2_x_std"), row([2.0, 2.0, 1e6]));
            arrays.insert(format!("{view}/v2_perp_std"), row([4.0, 4.0, 1e6]));
            arrays.insert(format!("{view}/periods_observed"), row([4.0; 3]));
        }
        Profiles { path: "p.h5".into(), arrays, attrs: Default::default() }
    }

    #[test]
    fn the_sampling_error_sums_the_components_variances_as_e_t_sums_them() {
        let v = velocity_accuracy(&profiles(), "", 1, false).unwrap();
        assert_eq!(v["et_relative_l2_frame15"], json!(0.1));
        // per slice (1 + 1) / 4 + 4 + 4 = 8.5 against a true E_T of 10
        let expected = (8.5f64).sqrt() / 10.0;
        let got = v["et_sampling_l2_frame15"].as_f64().unwrap();
        assert!((got - expected).abs() < 1e-4, "{got} against {expected}");
        assert_eq!(v["et_sampling_l2_mean_over_phases"], v["et_sampling_l2_frame15"]);
    }

    #[test]
    fn the_configured_mode_gets_its_component_ratios_unless_both_modes_are_compared() {
        let mut p = profiles();
        let row = |v: [f64; 3]| (vec![1, 3], v.to_vec());
        // ⟨Vx²⟩ of the bottom view 0.9 of its truth in the two slices where the truth is known
        p.arrays.insert("bottom/v2_x".into(), row([1.8, 1.8, f64::NAN]));
        p.arrays.insert("bottom/coverage".into(), row([0.1, 0.3, f64::NAN]));
        let v = velocity_accuracy(&p, "", 1, true).unwrap();
        assert_eq!(v["v2_x_bottom_ratio"], json!(0.9));
        assert_eq!(v["coverage_bottom_mean"], json!(0.2));
        assert_eq!(v["coverage_bottom_min_slice"], json!(0.1));
        assert!(!v.contains_key("v2_y_bottom_ratio"), "no ⟨Vy²⟩ profile, no ratio");
        let edges = (vec![4], vec![0.0, 1.0, 2.0, 3.0]);
        p.arrays.insert("edges_mm".into(), edges);
        p.arrays.insert("truth/density".into(), row([1.0; 3]));
        for name in DENSITY_PROFILES {
            p.arrays.insert(name.into(), row([1.0; 3]));
        }
        let alone = accuracy(&p, 1).unwrap();
        assert_eq!(alone["velocity"]["v2_x_bottom_ratio"], json!(0.9));
        p.arrays.insert("rods/et".into(), row([11.0, 11.0, f64::NAN]));
        p.arrays.insert("rods/bottom/v2_x".into(), row([2.2, 2.2, f64::NAN]));
        let compared = accuracy(&p, 1).unwrap();
        assert!(compared["velocity"].get("v2_x_bottom_ratio").is_none(), "the prefixed groups carry the ratios");
        assert_eq!(compared["velocity"]["rods"]["v2_x_bottom_ratio"], json!(1.1));
    }
}
