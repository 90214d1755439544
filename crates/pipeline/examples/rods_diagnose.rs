//! Diagnoses the rods mode on a simulated trajectory: renders frames of one view, tracks
//! them, and matches the rods found with the true projected rods (centre within 2 px, angle
//! within 0.15 rad unless end-on). Prints, per frame, the rods the view should show, found,
//! measured and linked, the centre error of the matched rods and the velocity error of the
//! links, and the time per frame; at the end, the selection of the linked rods (by true
//! displacement, per 80 px bin of x, within each frame's bin) and how often a link continues
//! a link of the same track, by its speed (the continuation of chains would select against
//! fast rods if it fell with speed).
//!
//!     cargo run --release -p pipeline --example rods_diagnose -- out/trajectory.h5 [frames] [bottom|front]

use anyhow::Result;
use formats::{CameraFile, TrajectoryReader};
use render::View;
use std::time::Instant;

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let reader = TrajectoryReader::open(std::path::Path::new(&args[1]))?;
    let frames: usize = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(30);
    let view: View = args.get(3).map_or(Ok(View::Bottom), |s| s.parse())?;
    let cfg = reader.config()?;
    let renderer = pipeline::renderers(&cfg, &[view]).remove(0);
    let camera = CameraFile::from_config(&cfg, &[view]);
    let cam = camera.view(view).unwrap().clone();
    let mut params = pipeline::rod_params(&cfg, cam.px_per_mm);
    let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<f64>().ok());
    params.min_visible = env("MINVIS").unwrap_or(params.min_visible);
    params.max_position_std_px = env("STD").unwrap_or(params.max_position_std_px);
    params.max_residual_noise = env("RESID").unwrap_or(params.max_residual_noise);
    params.max_leverage_px = env("LEV").unwrap_or(params.max_leverage_px);
    params.sweeps = env("SWEEPS").map(|v| v as usize).unwrap_or(params.sweeps);
    params.detect_rounds = env("ROUNDS").map(|v| v as usize).unwrap_or(params.detect_rounds);
    let mut tracker = rods::RodTracker::new(params, cam.width_px, cam.height_px)?;
    let ppm = cam.px_per_mm * 1e3;
    let (mut prev_truth, mut total_time) = (None::<Vec<([f64; 2], f64, bool)>>, 0.0);
    let mut sums = [0f64; 8];
    // Σ|d|² of the good links' true and measured displacements, of the wrong links, of all rods.
    let mut sq = [0f64; 4];
    // Per x bin of 80 px: Σd² and count of the good links' true displacements and of all rods.
    let mut bins = vec![[0f64; 4]; cam.width_px / 80 + 1];
    // Per bin, the good links' true d² over their frame's bin mean, summed, and the links: the
    // selection within the profiles' (phase, slice) bins, free of the phases' mix.
    let mut within = vec![[0f64; 2]; bins.len()];
    // Per true displacement bucket of 2 px: rods, rods linked, rods fitted at k within 2 px.
    let mut speed = [[0f64; 3]; 8];
    // Fits matching a true rod: their count and Σ centre error², and per gate of a
    // measurement those failing it and those failing only it.
    let (mut true_fits, mut true_err2) = (0.0, 0.0);
    let (mut failing, mut failing_alone) = ([0f64; 6], [0f64; 6]);
    // Good links: (80-px bin, true d² over its frame's bin mean, measured |d| px, has a
    // link of the same track in the frame before) — the continuation of link chains.
    let mut chained: Vec<(usize, f64, f64, bool)> = Vec::new();
    let mut prev_ids: std::collections::HashSet<u64> = Default::default();
    // [central 320-720 px, outer][class of d² over its frame's bin mean]: rods, measured in
    // the frame before, measured in this frame, linked, measured in both.
    let mut relative = [[[0f64; 5]; 6]; 2];
    // The rods measured in the frame before: track and centre.
    let mut prev_measured: Vec<(u64, [f64; 2])> = Vec::new();
    // Rods measured in the frame before and not in this one, [slow (d² below its bin mean),
    // fast]: the track's fit dropped, within 1 px of the true centre, 1-3 px, farther.
    let mut unmeasured = [[0f64; 4]; 2];
    // Of those whose fit stayed within 1 px, [slow, fast]: the gates each fails.
    let mut near_failing = [[0f64; 6]; 2];
    for k in 0..frames.min(reader.len()) {
        let snap = reader.snapshot(k)?;
        let img = renderer.render(&snap, k as u64);
        let mask = pipeline::container_mask(&camera, &cam, view, k as f64 / camera.fps);
        if k == 0 && std::env::var("ORACLE").is_ok() {
            let shapes: Vec<rods::RodShape> = snap
                .position
                .iter()
                .zip(&snap.axis)
                .map(|(p, a)| {
                    let (q, b) = (view.project(*p), view.project(*a));
                    rods::RodShape {
                        centre: [cam.center_px[0] + q[0] * ppm, cam.center_px[1] + q[1] * ppm],
                        theta: b[1].atan2(b[0]),
                        half_length: b[0].hypot(b[1]) * params.max_half_length_px,
                    }
                })
                .collect();
            tracker.add_tracks(&shapes);
        }
        let t = Instant::now();
        let f = tracker.push(&img.data, Some(&mask))?;
        let dt = t.elapsed().as_secs_f64();
        total_time += dt;
        let truth: Vec<([f64; 2], f64, bool)> = snap
            .position
            .iter()
            .zip(&snap.axis)
            .map(|(p, a)| {
                let (q, b) = (view.project(*p), view.project(*a));
                let c = [cam.center_px[0] + q[0] * ppm, cam.center_px[1] + q[1] * ppm];
                (c, b[1].atan2(b[0]), b[0].hypot(b[1]) < rods::END_ON_FRACTION)
            })
            .collect();
        let inside: Vec<usize> = (0..truth.len())
            .filter(|&i| {
                let c = truth[i].0;
                c[0] >= 0.0
                    && c[1] >= 0.0
                    && (c[0] as usize) < cam.width_px
                    && (c[1] as usize) < cam.height_px
                    && mask[c[1] as usize * cam.width_px + c[0] as usize] != 0
            })
            .collect();
        let matches = |c: [f64; 2], th: f64| -> Option<usize> {
            inside.iter().copied().find(|&i| {
                let (tc, tt, end_on) = truth[i];
                (tc[0] - c[0]).hypot(tc[1] - c[1]) < 2.0 && (end_on || rods::angle_difference(tt, th).abs() < 0.15)
            })
        };
        let (mut found, mut measured, mut err2, mut wrong) = (0, 0, 0.0, 0);
        for r in &f.rods {
            match matches(r.shape.centre, r.shape.theta) {
                Some(i) => {
                    found += 1;
                    let e = (truth[i].0[0] - r.shape.centre[0]).hypot(truth[i].0[1] - r.shape.centre[1]);
                    (true_fits, true_err2) = (true_fits + 1.0, true_err2 + e * e);
                    let passed = params.gates_passed(&r.quality, f.max_residual);
                    for (n, _) in passed.iter().enumerate().filter(|(_, &p)| !p) {
                        failing[n] += 1.0;
                    }
                    if let [n] = (0..6).filter(|&n| !passed[n]).collect::<Vec<_>>()[..] {
                        failing_alone[n] += 1.0;
                    }
                    if r.measured {
                        measured += 1;
                        err2 +=
                            (truth[i].0[0] - r.shape.centre[0]).powi(2) + (truth[i].0[1] - r.shape.centre[1]).powi(2);
                    }
                }
                None => wrong += 1,
            }
        }
        let (mut verr2, mut vtrue2, mut good_links, mut bad_links) = (0.0, 0.0, 0, 0);
        let mut all2 = 0.0;
        if let Some(pt) = &prev_truth {
            let bin_of = |i: usize| (pt[i].0[0].max(0.0) as usize / 80).min(cam.width_px / 80);
            let d2 = |i: usize| (truth[i].0[0] - pt[i].0[0]).powi(2) + (truth[i].0[1] - pt[i].0[1]).powi(2);
            let mut frame_bins = vec![[0f64; 2]; bins.len()];
            for i in 0..truth.len() {
                frame_bins[bin_of(i)][0] += d2(i);
                frame_bins[bin_of(i)][1] += 1.0;
            }
            for i in 0..truth.len() {
                let d = (truth[i].0[0] - pt[i].0[0]).hypot(truth[i].0[1] - pt[i].0[1]);
                let sb = &mut speed[((d / 2.0) as usize).min(7)];
                sb[0] += 1.0;
                let near = |c: [f64; 2], t: [f64; 2]| (c[0] - t[0]).hypot(c[1] - t[1]) < 2.0;
                let linked = f.links.iter().any(|l| near(l.from.centre, pt[i].0) && near(l.to.centre, truth[i].0));
                let now = f.rods.iter().any(|r| r.measured && near(r.shape.centre, truth[i].0));
                sb[1] += linked as u8 as f64;
                sb[2] += now as u8 as f64;
                let b = &mut bins[bin_of(i)];
                b[2] += d2(i);
                b[3] += 1.0;
                let fb = frame_bins[bin_of(i)];
                let rel = d2(i) / (fb[0] / fb[1]);
                let class = [0.25, 0.5, 1.0, 2.0, 4.0].iter().filter(|&&e| rel >= e).count();
                let c = &mut relative[!(320.0..720.0).contains(&pt[i].0[0]) as usize][class];
                c[0] += 1.0;
                // the track measured near the rod in the frame before, if any
                let before = prev_measured.iter().find(|(_, m)| near(*m, pt[i].0)).map(|&(id, _)| id);
                for (n, v) in [before.is_some(), now, linked, before.is_some() && now].into_iter().enumerate() {
                    c[n + 1] += v as u8 as f64;
                }
                let fast = (rel >= 1.0) as usize;
                if let (false, Some(id)) = (now, before) {
                    let fit = f.rods.iter().find(|r| r.id == id);
                    let e = fit.map_or(f64::INFINITY, |r| {
                        (r.shape.centre[0] - truth[i].0[0]).hypot(r.shape.centre[1] - truth[i].0[1])
                    });
                    let k = if fit.is_none() { 0 } else { 1 + (e >= 1.0) as usize + (e >= 3.0) as usize };
                    unmeasured[fast][k] += 1.0;
                    if let (1, Some(fit)) = (k, fit) {
                        let passed = params.gates_passed(&fit.quality, f.max_residual);
                        for (n, c) in near_failing[fast].iter_mut().enumerate() {
                            *c += !passed[n] as u8 as f64;
                        }
                    }
                }
            }
            all2 = (0..truth.len()).map(d2).sum::<f64>();
            sq[3] += all2;
            all2 /= truth.len() as f64;
            for l in &f.links {
                let i = pt.iter().position(|(tc, ..)| (tc[0] - l.from.centre[0]).hypot(tc[1] - l.from.centre[1]) < 2.0);
                match i {
                    Some(i) if (truth[i].0[0] - l.to.centre[0]).hypot(truth[i].0[1] - l.to.centre[1]) < 2.0 => {
                        let d = l.displacement();
                        let td = [truth[i].0[0] - pt[i].0[0], truth[i].0[1] - pt[i].0[1]];
                        verr2 += (d[0] - td[0]).powi(2) + (d[1] - td[1]).powi(2);
                        vtrue2 += td[0] * td[0] + td[1] * td[1];
                        good_links += 1;
                        let fb = frame_bins[bin_of(i)];
                        within[bin_of(i)][0] += d2(i) / (fb[0] / fb[1]);
                        chained.push((bin_of(i), d2(i) / (fb[0] / fb[1]), d[0].hypot(d[1]), prev_ids.contains(&l.id)));
                        within[bin_of(i)][1] += 1.0;
                        let b = &mut bins[bin_of(i)];
                        b[0] += td[0] * td[0] + td[1] * td[1];
                        b[1] += 1.0;
                        sq[0] += td[0] * td[0] + td[1] * td[1];
                        let d = l.displacement();
                        sq[1] += d[0] * d[0] + d[1] * d[1];
                    }
                    _ => {
                        bad_links += 1;
                        let d = l.displacement();
                        sq[2] += d[0] * d[0] + d[1] * d[1];
                    }
                }
            }
        }
        println!(
            "frame {k:4}: {} rods inside, {} fitted ({found} true, {wrong} not), {measured} measured (centre rms {:.3} px), {} links ({good_links} good, {bad_links} wrong; displacement rms error {:.3} px of rms {:.2}; all rods {:.2}), {:.1} ms",
            inside.len(),
            f.rods.len(),
            (err2 / measured.max(1) as f64).sqrt(),
            f.links.len(),
            (verr2 / good_links.max(1) as f64).sqrt(),
            (vtrue2 / good_links.max(1) as f64).sqrt(),
            all2.sqrt(),
            dt * 1e3
        );
        for (s, v) in sums.iter_mut().zip([
            inside.len(),
            f.rods.len(),
            found,
            measured,
            f.links.len(),
            good_links,
            bad_links,
            wrong,
        ]) {
            *s += v as f64;
        }
        if let Ok(path) = std::env::var("OVERLAY") {
            if k + 1 == frames.min(reader.len()) {
                overlay(&path, &img.data, cam.width_px, cam.height_px, &truth, &f)?;
            }
        }
        prev_truth = Some(truth);
        prev_ids = f.links.iter().map(|l| l.id).collect();
        prev_measured = f.rods.iter().filter(|r| r.measured).map(|r| (r.id, r.shape.centre)).collect();
    }
    let n = frames.min(reader.len()) as f64;
    println!(
        "mean per frame: {:.1} inside, {:.1} fitted, {:.1} true, {:.1} measured, {:.1} links ({:.1} good, {:.1} wrong), {:.1} phantoms; {:.1} ms per frame",
        sums[0] / n, sums[1] / n, sums[2] / n, sums[3] / n, sums[4] / n, sums[5] / n, sums[6] / n, sums[7] / n, total_time / n * 1e3
    );
    println!(
        "mean squared displacement: good links (truth) / all rods {:.3}, measured / truth over good links {:.3}, all links / all rods {:.3}",
        sq[0] / sums[5] / (sq[3] / (sums[0] / n * (n - 1.0))),
        sq[1] / sq[0],
        (sq[1] + sq[2]) / (sums[5] + sums[6]) / (sq[3] / (sums[0] / n * (n - 1.0)))
    );
    let per_bin: Vec<String> = bins
        .iter()
        .filter(|b| b[1] >= 20.0)
        .map(|b| format!("{:.2} ({})", (b[0] / b[1]) / (b[2] / b[3]), b[1]))
        .collect();
    let per_speed: Vec<String> = speed
        .iter()
        .enumerate()
        .map(|(k, b)| {
            format!("{}-{} px: {:.2} linked, {:.2} measured ({})", 2 * k, 2 * k + 2, b[1] / b[0], b[2] / b[0], b[0])
        })
        .collect();
    let share = |counts: &[f64; 6]| -> Vec<String> {
        rods::MEASUREMENT_GATES.iter().zip(counts).map(|(g, c)| format!("{g} {:.3}", c / true_fits)).collect()
    };
    println!(
        "fits matching a true rod: {true_fits} (centre rms {:.2} px); failing: {}; failing only that gate: {}",
        (true_err2 / true_fits).sqrt(),
        share(&failing).join(", "),
        share(&failing_alone).join(", ")
    );
    println!("by true displacement: {}", per_speed.join("; "));
    println!("per 80-px x bin, good links' true ⟨d²⟩ / all rods' ⟨d²⟩ (links): {}", per_bin.join(", "));
    let per_bin_frame: Vec<String> =
        within.iter().filter(|b| b[1] >= 20.0).map(|b| format!("{:.2} ({})", b[0] / b[1], b[1])).collect();
    let (rel, links) = within.iter().fold((0.0, 0.0), |(r, n), b| (r + b[0], n + b[1]));
    println!(
        "the same within each frame (true d² over its frame's bin mean, averaged over the links): {:.3} overall; per bin {}",
        rel / links,
        per_bin_frame.join(", ")
    );
    // Links with a predecessor per 2-px class of measured |d|, and the within-frame selection
    // with each link weighted by 1 / that share.
    let mut cls = [[0f64; 2]; 8];
    for &(_, _, d, p) in &chained {
        let c = &mut cls[((d / 2.0) as usize).min(7)];
        c[0] += 1.0;
        c[1] += p as u8 as f64;
    }
    let q = |d: f64| {
        let c = cls[((d / 2.0) as usize).min(7)];
        c[1] / c[0]
    };
    println!(
        "links with a link of the same track just before, per 2-px class of measured |d|: {}",
        cls.iter().map(|c| format!("{:.2} ({})", c[1] / c[0], c[0])).collect::<Vec<_>>().join(", ")
    );
    for (name, region) in ["central 320-720 px", "outer"].iter().zip(&relative) {
        let classes = ["<0.25", "0.25-0.5", "0.5-1", "1-2", "2-4", ">=4"];
        println!(
            "{name}, by true d² over its frame's bin mean: share measured in the frame before / in this frame / linked; linked of those measured in both: {}",
            classes
                .iter()
                .zip(region)
                .map(|(n, c)| {
                    format!("{n}: {:.3} / {:.3} / {:.3}; {:.2} ({})", c[1] / c[0], c[2] / c[0], c[3] / c[0], c[3] / c[4], c[0])
                })
                .collect::<Vec<_>>()
                .join("; ")
        );
    }
    for (name, u) in ["slower than their bin's mean", "faster"].iter().zip(&unmeasured) {
        let n: f64 = u.iter().sum();
        println!(
            "rods measured in the frame before and not in this one, {name} ({n}): fit dropped {:.2}, within 1 px {:.2}, 1-3 px {:.2}, farther {:.2}",
            u[0] / n, u[1] / n, u[2] / n, u[3] / n
        );
    }
    for (name, (g, u)) in ["slower", "faster"].iter().zip(near_failing.iter().zip(&unmeasured)) {
        let fails: Vec<String> =
            rods::MEASUREMENT_GATES.iter().zip(g).map(|(n, c)| format!("{n} {:.2}", c / u[1])).collect();
        println!("  of those {name} whose fit stayed within 1 px, failing: {}", fails.join(", "));
    }
    let mut wb = vec![[0f64; 2]; bins.len()];
    for &(b, r, d, _) in &chained {
        wb[b][0] += r / q(d);
        wb[b][1] += 1.0 / q(d);
    }
    let (wr, ww) = wb.iter().fold((0.0, 0.0), |(r, n), b| (r + b[0], n + b[1]));
    println!(
        "within each frame, links weighted by 1 / that share: {:.3} overall; per bin {}",
        wr / ww,
        wb.iter()
            .zip(&within)
            .filter(|(_, b)| b[1] >= 20.0)
            .map(|(w, _)| format!("{:.2}", w[0] / w[1]))
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}

/// The frame with the true centres (green), fitted axes (red; blue when measured).
fn overlay(
    path: &str,
    img: &[u8],
    w: usize,
    h: usize,
    truth: &[([f64; 2], f64, bool)],
    f: &rods::RodFrame,
) -> Result<()> {
    let mut out = image::RgbImage::from_fn(w as u32, h as u32, |x, y| {
        let v = img[y as usize * w + x as usize];
        image::Rgb([v, v, v])
    });
    let mut put = |x: f64, y: f64, c: [u8; 3]| {
        if x >= 0.0 && y >= 0.0 && (x as u32) < w as u32 && (y as u32) < h as u32 {
            out.put_pixel(x as u32, y as u32, image::Rgb(c));
        }
    };
    for r in &f.rods {
        let [a, b] = r.shape.ends();
        let c = if r.measured { [40, 120, 255] } else { [255, 40, 40] };
        for s in 0..=100 {
            let t = s as f64 / 100.0;
            put(a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t, c);
        }
    }
    for (c, ..) in truth {
        for dx in -1..=1 {
            for dy in -1..=1 {
                put(c[0] + dx as f64, c[1] + dy as f64, [0, 230, 0]);
            }
        }
    }
    out.save(path)?;
    Ok(())
}
