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
        // Tips: (index, direction into the rod).
        let n_ring = 72;
        let mut tips: Vec<(usize, f64)> = Vec::new();
        for (i, p) in tracks.p0.iter().enumerate() {
            let (x, y) = (p[0] as f64, p[1] as f64);
            let dark_at: Vec<bool> = (0..n_ring)
                .map(|j| {
                    let phi = j as f64 * std::f64::consts::TAU / n_ring as f64;
                    at(x + ring * phi.cos(), y + ring * phi.sin()) > dark_level
                })
                .collect();
            let n_dark = dark_at.iter().filter(|&&d| d).count();
            if n_dark == 0 || n_dark == n_ring {
                continue;
            }
            // one contiguous dark arc: exactly one light -> dark transition around the ring
            let rises = (0..n_ring).filter(|&j| dark_at[j] && !dark_at[(j + n_ring - 1) % n_ring]).count();
            let width = n_dark as f64 * 360.0 / n_ring as f64;
            if rises != 1 || !(env("ARCMIN", 25.0)..=env("ARCMAX", 110.0)).contains(&width) {
                continue;
            }
            let (sx, sy) = (0..n_ring).filter(|&j| dark_at[j]).fold((0.0, 0.0), |(sx, sy), j| {
                let phi = j as f64 * std::f64::consts::TAU / n_ring as f64;
                (sx + phi.cos(), sy + phi.sin())
            });
            tips.push((i, sy.atan2(sx)));
        }
        // Pairs: each tip points at the other within max_turn, distance fits, shadow between.
        let turn = |dir: f64, dx: f64, dy: f64| rods::angle_difference(dir, dy.atan2(dx)).abs();
        let (s_min, s_max) = (env("SMIN", 0.3) * (l_px - d_px), l_px + env("SPLUS", 4.0));
        let mut best: Vec<Option<(usize, f64)>> = vec![None; tips.len()];
        for (ta, &(ia, da)) in tips.iter().enumerate() {
            for (tb, &(ib, db)) in tips.iter().enumerate() {
                if tb == ta {
                    continue;
                }
                let (pa, pb) = (tracks.p0[ia], tracks.p0[ib]);
                let (dx, dy) = ((pb[0] - pa[0]) as f64, (pb[1] - pa[1]) as f64);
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
                    at(pa[0] as f64 + t * dx, pa[1] as f64 + t * dy) > dark_level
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
            let (ia, ib) = (tips[ta].0, tips[tb].0);
            let c0 = [(tracks.p0[ia][0] + tracks.p0[ib][0]) as f64 / 2.0, (tracks.p0[ia][1] + tracks.p0[ib][1]) as f64 / 2.0];
            let c1 = [(tracks.p1[ia][0] + tracks.p1[ib][0]) as f64 / 2.0, (tracks.p1[ia][1] + tracks.p1[ib][1]) as f64 / 2.0];
            let th = ((tracks.p0[ib][1] - tracks.p0[ia][1]) as f64).atan2((tracks.p0[ib][0] - tracks.p0[ia][0]) as f64);
            let m = inside.iter().copied().find(|&i| {
                (t0[i].0[0] - c0[0]).hypot(t0[i].0[1] - c0[1]) < 3.0 && rods::angle_difference(t0[i].1, th).abs() < 0.15
            });
            if let Some(i) = m {
                if seen[i] {
                    continue;
                }
                seen[i] = true;
                matched += 1;
                let (dm, dt) = ([c1[0] - c0[0], c1[1] - c0[1]], [t1[i].0[0] - t0[i].0[0], t1[i].0[1] - t0[i].0[1]]);
                err2 += (dm[0] - dt[0]).powi(2) + (dm[1] - dt[1]).powi(2);
                true2 += d2(i);
                meas2 += dm[0] * dm[0] + dm[1] * dm[1];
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
