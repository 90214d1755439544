//! lk against cv2.calcOpticalFlowPyrLK, forward and backward (fixtures from
//! make_fixtures.py).

mod common;

use common::{load_png, quantile, read_rows};
use tracking::{lk, GrayImage, LkParams};

struct Agreement {
    status: f64,
    exact: f64,
    median: f64,
    p99: f64,
    error_median: f64,
}

/// Compares one direction: `cols` = (x, y, status, err) columns of the expected output.
fn compare(ours: &tracking::LkResult, rows: &[Vec<f64>], cols: [usize; 4]) -> Agreement {
    let n = rows.len();
    let same_status = (0..n).filter(|&i| ours.status[i] == (rows[i][cols[2]] != 0.0)).count();
    let both: Vec<usize> = (0..n).filter(|&i| ours.status[i] && rows[i][cols[2]] != 0.0).collect();
    let d: Vec<f64> = both
        .iter()
        .map(|&i| {
            // The fixtures print float32 values with 9 digits: parse back to float32 first.
            let (x, y) = (rows[i][cols[0]] as f32, rows[i][cols[1]] as f32);
            ((ours.points[i][0] - x) as f64).hypot((ours.points[i][1] - y) as f64)
        })
        .collect();
    let e: Vec<f64> = both.iter().map(|&i| (ours.error[i] as f64 - rows[i][cols[3]]).abs()).collect();
    let exact = d.iter().filter(|&&v| v == 0.0).count() as f64 / d.len() as f64;
    Agreement {
        status: same_status as f64 / n as f64,
        exact,
        median: quantile(&d, 0.5),
        p99: quantile(&d, 0.99),
        error_median: quantile(&e, 0.5),
    }
}

fn check(pair: &str, window: usize, max_level: usize) {
    let (a, w, h) = load_png(&format!("{pair}_a.png"));
    let (b, _, _) = load_png(&format!("{pair}_b.png"));
    let (a, b) = (GrayImage::new(&a, w, h).unwrap(), GrayImage::new(&b, w, h).unwrap());
    let rows = read_rows(&format!("{pair}_lk{window}.txt"));
    let params = LkParams { window_px: window, max_level, ..LkParams::default() };
    let p0: Vec<[f32; 2]> = rows.iter().map(|r| [r[0] as f32, r[1] as f32]).collect();
    let fwd = lk(a, b, &p0, &params).unwrap();
    // Backward from OpenCV's forward output, so both directions are compared separately.
    let p1: Vec<[f32; 2]> = rows.iter().map(|r| [r[2] as f32, r[3] as f32]).collect();
    let bwd = lk(b, a, &p1, &params).unwrap();
    for (name, ours, cols) in [("forward", &fwd, [2, 3, 4, 5]), ("backward", &bwd, [6, 7, 8, 9])] {
        let g = compare(ours, &rows, cols);
        println!(
            "{pair} window {window} {name}: {} points, status agreement {:.4}, bit-identical positions {:.4}, position difference median {:.2e} p99 {:.2e} px, error difference median {:.2e}",
            rows.len(), g.status, g.exact, g.median, g.p99, g.error_median
        );
        assert!(g.status >= 0.99, "{pair} {name}: status agreement {}", g.status);
        assert!(g.median <= 0.01, "{pair} {name}: median {}", g.median);
        assert!(g.p99 <= 0.1, "{pair} {name}: p99 {}", g.p99);
        assert!(g.error_median <= 1e-3, "{pair} {name}: error median {}", g.error_median);
    }
}

#[test]
fn rods_lk_matches_opencv() {
    check("rods", 30, 2);
}

#[test]
fn piv_lk_matches_opencv() {
    check("piv1", 30, 2);
    check("piv1", 21, 3);
    check("piv4", 30, 2);
}
