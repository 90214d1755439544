//! Rendering speed of the paper's 367-rod case: 3 mm x 1 mm rods placed at random in the
//! 40 x 30 x 30 mm box with random orientations, 1024 x 900 px at 20 px/mm, blur σ = 1 px
//! and read noise σ = 3 (the default camera). One frame per iteration on one thread.
//!
//! Criterion measures wall time, which other processes on a shared machine inflate; on
//! Linux the bench first prints frames/s per core from the rendering thread's own CPU time
//! over 2000 frames of each view (`RENDER_CPU_FRAMES` frames if set: a few under callgrind,
//! with a benchmark filter that matches nothing, count the instructions per frame).

use config::{Camera, Config, Snapshot};
use criterion::{criterion_group, Criterion, Throughput};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use render::{Renderer, View};

fn random_gas(cfg: &Config, seed: u64) -> Snapshot {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let g = cfg.geometry();
    let reach = cfg.particles.length_mm * 0.5e-3;
    let half = [g.gap_m / 2.0 - reach, g.half_y_m - reach, g.half_z_m - reach];
    let mut snap = Snapshot { time: 0.0, piston_x: g.pistons(0.0).0, ..Snapshot::default() };
    for _ in 0..cfg.particles.count {
        snap.position.push(half.map(|h| rng.random_range(-h..h)));
        let axis = loop {
            let v: [f64; 3] = [0; 3].map(|_| rng.random_range(-1.0..1.0));
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if n > 0.1 && n <= 1.0 {
                break v.map(|c| c / n);
            }
        };
        snap.axis.push(axis);
        snap.velocity.push([0.0; 3]);
        snap.angular_velocity.push([0.0; 3]);
    }
    snap
}

fn bench(c: &mut Criterion) {
    let cfg = Config::embedded_default();
    let camera = Camera::default();
    let snap = random_gas(&cfg, 7);
    let mut group = c.benchmark_group("render_367_rods_1024x900");
    group.throughput(Throughput::Elements(1));
    for view in View::ALL {
        let r = Renderer::new(&camera, view, 3e-3, 1e-3, cfg.geometry(), 1);
        let mut k = 0u64;
        group.bench_function(view.name(), |b| {
            b.iter(|| {
                k += 1;
                r.render(&snap, k)
            })
        });
        group.bench_function(format!("{}_coverage_only", view.name()), |b| b.iter(|| r.shadow_coverage(&snap)));
    }
    group.finish();
}

/// CPU seconds (user + system) used by the calling thread so far, from /proc (10 ms ticks).
fn thread_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/thread-self/stat").ok()?;
    let fields: Vec<&str> = stat[stat.rfind(')')? + 2..].split(' ').collect();
    let ticks = |i: usize| fields.get(i)?.parse::<f64>().ok();
    Some((ticks(11)? + ticks(12)?) / 100.0)
}

fn cpu_time_report() {
    let cfg = Config::embedded_default();
    let snap = random_gas(&cfg, 7);
    for view in View::ALL {
        let r = Renderer::new(&Camera::default(), view, 3e-3, 1e-3, cfg.geometry(), 1);
        let frames = std::env::var("RENDER_CPU_FRAMES").ok().and_then(|v| v.parse().ok()).unwrap_or(2000);
        let Some(start) = thread_cpu_s() else { return };
        for k in 0..frames {
            std::hint::black_box(r.render(&snap, k));
        }
        let cpu = thread_cpu_s().unwrap_or(start) - start;
        println!(
            "{}: {:.3} ms CPU per frame, {:.0} frames/s per core ({frames} frames)",
            view.name(),
            cpu * 1e3 / frames as f64,
            frames as f64 / cpu
        );
    }
}

criterion_group!(benches, bench);

fn main() {
    cpu_time_report();
    benches();
    Criterion::default().configure_from_args().final_summary();
}
