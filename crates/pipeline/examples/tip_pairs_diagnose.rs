//! Experiment: rods as pairs of tracked tips. A rod's two end points move with
//! v ± d/dt[(h + r)·â], so the mean of their displacements is the centre's, with no rotation
//! bias. The paper's sparse tracks (Shi-Tomasi corners, LK, forward-backward check) are
//! classified as tips (one dark arc of about 60° on a circle of one diameter around the
//! corner, pointing into the rod) and tips are paired when each points at the other, their
//! distance fits a rod and the segment between them is shadow. Prints, per frame pair, the
//! rods in view, tips, pairs, pairs matching a true rod, the displacement error and the
//! selection (true ⟨d²⟩ of the matched rods over all).
//!
//!     cargo run --release -p pipeline --example tip_pairs_diagnose -- out/trajectory.h5 [frames] [bottom|front]

use anyhow::Result;
use formats::{CameraFile, TrajectoryReader};
use render::View;
use tracking::{track_sparse, GrayImage, SparseParams};

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let reader = TrajectoryReader::open(std::path::Path::new(&args[1]))?;
    let frames: usize = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(30);
    let view: View = args.get(3).map_or(Ok(View::Bottom), |s| s.parse())?;
    let env = |k: &str, d: f64| std::env::var(k).ok().and_then(|v| v.parse::<f64>().ok()).unwrap_or(d);
    let cfg = reader.config()?;
    let renderer = pipeline::renderers(&cfg, &[view]).remove(0);
    let camera = CameraFile::from_config(&cfg, &[view]);
    let cam = camera.view(view).unwrap().clone();
    let (w, h) = (cam.width_px, cam.height_px);
    let ppm = cam.px_per_mm * 1e3;
    let d_px = cfg.particles.diameter_mm * cam.px_per_mm;
    let l_px = cfg.particles.length_mm * cam.px_per_mm;
    let params = SparseParams::default();
    let ring = env("RING", 1.0) * d_px;
    let max_turn = env("TURN", 20.0).to_radians();
    let dark_level = env("DARK", 0.5) as f32;
    let project = |snap: &config::Snapshot| -> Vec<([f64; 2], f64, f64)> {
        snap.position
            .iter()
            .zip(&snap.axis)
            .map(|(p, a)| {
                let (q, b) = (view.project(*p), view.project(*a));
                ([cam.center_px[0] + q[0] * ppm, cam.center_px[1] + q[1] * ppm], b[1].atan2(b[0]), b[0].hypot(b[1]))
            })
            .collect()
    };
    let mut total = [0f64; 8];
    for k in 0..frames.min(reader.len() - 1) {
        let (s0, s1) = (reader.snapshot(k)?, reader.snapshot(k + 1)?);
        let (a, b) = (renderer.render(&s0, k as u64), renderer.render(&s1, k as u64 + 1));
        let mask = pipeline::container_mask(&camera, &cam, view, k as f64 / camera.fps);
        let tracks = track_sparse(
            GrayImage::new(&a.data, w, h)?,
            GrayImage::new(&b.data, w, h)?,
            Some(GrayImage::new(&mask, w, h)?),
            &params,
        )?;
        let dark = rods::darkness::darkness(&a.data, w, h, Some(&mask));
        let at = |x: f64, y: f64| -> f32 {
            let (c, r) = (x.round(), y.round());
            if c < 0.0 || r < 0.0 || c as usize >= w || r as usize >= h {
                return 0.0;
            }
            dark.value[r as usize * w + c as usize]
        };
        if std::env::var_os("DEBUG").is_some() && k == 0 {
            let mut img = image::RgbImage::new(w as u32, h as u32);
            for (i, px) in img.pixels_mut().enumerate() {
                let g = a.data[i];
                *px = image::Rgb([g, g, if dark.value[i] > dark_level { 255 } else { g }]);
            }
            for p in &tracks.p0 {
                for dy in -2i32..=2 {
                    for dx in -2i32..=2 {
                        let (x, y) = (p[0] as i32 + dx, p[1] as i32 + dy);
                        if x >= 0 && y >= 0 && (x as usize) < w && (y as usize) < h {
                            img.put_pixel(x as u32, y as u32, image::Rgb([255, 0, 0]));
                        }
                    }
                }
            }
            img.save("/tmp/tp/debug.png")?;
            eprintln!("px/mm {} d_px {d_px} ring {ring} shadow {} background {}", cam.px_per_mm, dark.shadow_level, dark.background_level);
        }
        // Ends: cap centres e with outward direction â, searched around each corner: the
        // score is the darkness of the body behind e minus that beyond the cap and beside
        // the body (a free end scores 1).
        let r = d_px / 2.0;
        let score_at = |ex: f64, ey: f64, phi: f64| -> f64 {
            let (ax, ay, nx, ny) = (phi.cos(), phi.sin(), -phi.sin(), phi.cos());
            let mut body = 0.0;
            let mut out = 0.0;
            let mut side = 0.0;
            for ti in 0..4 {
                let t = r * (0.3 + 0.4 * ti as f64);
                for si in [-0.5, 0.0, 0.5] {
                    let s = r * si;
                    body += at(ex - t * ax + s * nx, ey - t * ay + s * ny) as f64;
                }
                for sgn in [-1.0, 1.0] {
                    side += at(ex - t * ax + sgn * 1.7 * r * nx, ey - t * ay + sgn * 1.7 * r * ny) as f64;
                }
            }
            for q in 0..7 {
                let psi = phi + (q as f64 - 3.0) * 0.35;
                out += at(ex + 1.7 * r * psi.cos(), ey + 1.7 * r * psi.sin()) as f64;
            }
            body / 12.0 - out / 7.0 - side / 8.0
        };
        let n_dir = 24;
        let mut ends: Vec<([f64; 2], f64, f64)> = Vec::new();
        for p in &tracks.p0 {
            let (x, y) = (p[0] as f64, p[1] as f64);
            let mut best = (f64::MIN, [0.0; 2], 0.0);
            for oy in -6..=6 {
                for ox in -6..=6 {
                    let (ex, ey) = (x + 2.0 * ox as f64, y + 2.0 * oy as f64);
                    if (ox * ox + oy * oy) as f64 * 4.0 > (1.5 * r).powi(2) || at(ex, ey) < dark_level {
                        continue;
                    }
                    for q in 0..n_dir {
                        let phi = q as f64 * std::f64::consts::TAU / n_dir as f64;
                        let sc = score_at(ex, ey, phi);
                        if sc > best.0 {
                            best = (sc, [ex, ey], phi);
                        }
                    }
                }
            }
            if best.0 > env("ENDMIN", 0.7) && !ends.iter().any(|e| (e.0[0] - best.1[0]).hypot(e.0[1] - best.1[1]) < r) {
                ends.push((best.1, best.2, best.0));
            }
        }
        let tips: Vec<(usize, f64)> = (0..ends.len()).map(|i| (i, ends[i].1 + std::f64::consts::PI)).collect();
        let tip_pos = |i: usize| ends[i].0;
        // Pairs: each tip points at the other within max_turn, distance fits, shadow between.
        let turn = |dir: f64, dx: f64, dy: f64| rods::angle_difference(dir, dy.atan2(dx)).abs();
        let (s_min, s_max) = (env("SMIN", 0.3) * (l_px - d_px), l_px - d_px + env("SPLUS", 4.0));
        let mut best: Vec<Option<(usize, f64)>> = vec![None; tips.len()];
        for (ta, &(ia, da)) in tips.iter().enumerate() {
            for (tb, &(ib, db)) in tips.iter().enumerate() {
                if tb == ta {
                    continue;
                }
                let (pa, pb) = (tip_pos(ia), tip_pos(ib));
                let (dx, dy) = (pb[0] - pa[0], pb[1] - pa[1]);
                let s = dx.hypot(dy);
                if s < s_min || s > s_max {
                    continue;
                }
                // directions are angles of vectors; compare as directions, not mod π
                let ta_err = (da - dy.atan2(dx) + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI;
                let tb_err = (db - (-dy).atan2(-dx) + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI;
                let _ = turn;
                if ta_err.abs() > max_turn || tb_err.abs() > max_turn {
                    continue;
                }
                let steps = (s / 2.0).ceil() as usize;
                let shadow = (1..steps).all(|q| {
                    let t = q as f64 / steps as f64;
                    at(pa[0] + t * dx, pa[1] + t * dy) > dark_level
                });
                if !shadow {
                    continue;
                }
                let score = ta_err.abs() + tb_err.abs();
                if best[ta].is_none_or(|(_, s)| score < s) {
                    best[ta] = Some((tb, score));
                }
            }
        }
        let pairs: Vec<(usize, usize)> = (0..tips.len())
            .filter_map(|ta| best[ta].filter(|&(tb, _)| tb > ta && best[tb].is_some_and(|(x, _)| x == ta)).map(|(tb, _)| (ta, tb)))
            .collect();
        let (t0, t1) = (project(&s0), project(&s1));
        let inside: Vec<usize> = (0..t0.len())
            .filter(|&i| {
                let c = t0[i].0;
                c[0] >= 0.0 && c[1] >= 0.0 && (c[0] as usize) < w && (c[1] as usize) < h && mask[c[1] as usize * w + c[0] as usize] != 0
            })
            .collect();
        let d2 = |i: usize| (t1[i].0[0] - t0[i].0[0]).powi(2) + (t1[i].0[1] - t0[i].0[1]).powi(2);
        let all2: f64 = inside.iter().map(|&i| d2(i)).sum::<f64>() / inside.len() as f64;
        let (mut matched, mut err2, mut true2, mut meas2) = (0usize, 0.0, 0.0, 0.0);
        let mut seen = vec![false; t0.len()];
        for &(ta, tb) in &pairs {
            let (pa, pb) = (tip_pos(tips[ta].0), tip_pos(tips[tb].0));
            let c0 = [(pa[0] + pb[0]) / 2.0, (pa[1] + pb[1]) / 2.0];
            let th = (pb[1] - pa[1]).atan2(pb[0] - pa[0]);
            let m = inside.iter().copied().find(|&i| {
                (t0[i].0[0] - c0[0]).hypot(t0[i].0[1] - c0[1]) < 3.0 && rods::angle_difference(t0[i].1, th).abs() < 0.15
            });
            if let Some(i) = m {
                if seen[i] {
                    continue;
                }
                seen[i] = true;
                matched += 1;
                err2 += (t0[i].0[0] - c0[0]).powi(2) + (t0[i].0[1] - c0[1]).powi(2);
                true2 += d2(i);
                meas2 += 0.0;
            }
        }
        let wrong = pairs.len() - matched;
        println!(
            "pair {k}: rods {} tracks {} tips {} pairs {} true {matched} ({:.0}%) wrong {wrong}; |err| rms {:.2} px; meas/true d² {:.3}; matched/all true d² {:.3}",
            inside.len(),
            tracks.p0.len(),
            tips.len(),
            pairs.len(),
            100.0 * matched as f64 / inside.len() as f64,
            (err2 / matched.max(1) as f64).sqrt(),
            meas2 / true2,
            true2 / matched.max(1) as f64 / all2
        );
        let add = [inside.len() as f64, tips.len() as f64, pairs.len() as f64, matched as f64, err2, true2, meas2, all2 * matched as f64];
        for (t, a) in total.iter_mut().zip(add) {
            *t += a;
        }
    }
    println!(
        "total: coverage {:.1}% , wrong pairs {:.1}% of pairs, |err| rms {:.2} px, meas/true d² {:.3}, selection {:.3}",
        100.0 * total[3] / total[0],
        100.0 * (total[2] - total[3]) / total[2],
        (total[4] / total[3]).sqrt(),
        total[6] / total[5],
        total[5] / total[7]
    );
    Ok(())
}
