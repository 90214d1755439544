"""Times cv2 and vipgran's `tracking` side by side on the frame pair of benches/track.rs
(the `rods` fixture, 1024 x 900, 367 rods): goodFeaturesToTrack (PyTrx settings) plus
forward and backward calcOpticalFlowPyrLK (window 30, maxLevel 2, 10 / 0.03), with
cv2.setNumThreads(1) and (2), against `examples/pair_timing.rs` (one pair on one thread,
and track_sparse_pairs over many pairs on all threads). The machine is shared, so the two
are measured in alternating rounds; medians and minima over rounds are compared.
Test-only reference (pip install opencv-python-headless numpy).

    cargo build --release -p tracking --example pair_timing
    python3 crates/tracking/bench/vs_cv2.py [rounds]
"""
import os
import re
import subprocess
import sys
import time

import cv2
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
FIX = os.path.join(HERE, "..", "tests", "fixtures")


def find_example():
    d = os.path.abspath(HERE)
    while d != "/":
        exe = os.path.join(d, "target", "release", "examples", "pair_timing")
        if os.path.exists(exe):
            return exe
        d = os.path.dirname(d)
    sys.exit("build it first: cargo build --release -p tracking --example pair_timing")


def pair_ms(a, b, repeats=15):
    crit = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 10, 0.03)
    lk = dict(winSize=(30, 30), maxLevel=2, criteria=crit)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        p0 = cv2.goodFeaturesToTrack(a, 50000, 0.1, 5.0, blockSize=3)
        p1, _, _ = cv2.calcOpticalFlowPyrLK(a, b, p0, None, **lk)
        p0r, _, _ = cv2.calcOpticalFlowPyrLK(b, a, p1, None, **lk)
        d = np.sqrt(((p0 - p0r) ** 2).sum(-1)).ravel()
        _ = p0[d < 10.0]
        times.append(time.perf_counter() - t0)
    return 1000 * float(np.median(times)), len(p0)


def rust_ms(exe):
    out = subprocess.run([exe, "16", "15"], check=True, capture_output=True, text=True).stdout
    one = float(re.search(r"rust, 1 thread: ([\d.]+) ms", out).group(1))
    many = re.search(r"rust, (\d+) threads over \d+ pairs: ([\d.]+) ms", out)
    return one, float(many.group(2)), int(many.group(1))


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    exe = find_example()
    a = cv2.imread(os.path.join(FIX, "rods_a.png"), cv2.IMREAD_GRAYSCALE)
    b = cv2.imread(os.path.join(FIX, "rods_b.png"), cv2.IMREAD_GRAYSCALE)
    rows = []
    for r in range(rounds):
        cv2.setNumThreads(1)
        c1, n = pair_ms(a, b)
        cv2.setNumThreads(2)
        c2, _ = pair_ms(a, b)
        r1, rn, threads = rust_ms(exe)
        rows.append((c1, c2, r1, rn))
        print(f"round {r}: cv2 {c1:.1f} ms (1 thread) {c2:.1f} ms (2 threads) | rust {r1:.1f} ms (1 thread) {rn:.1f} ms/pair ({threads} threads over pairs)")
    # Median: the typical figure on the shared machine; minimum: the least disturbed one.
    for name, stat in (("median", np.median), ("minimum", np.min)):
        c1, c2, r1, rn = stat(np.array(rows), axis=0)
        print(f"{name} of {rounds} rounds, {n} corners, cv2 {cv2.__version__}:")
        print(f"  cv2   1 thread {c1:.2f} ms/pair, 2 threads {c2:.2f} ms/pair")
        print(f"  rust  1 thread {r1:.2f} ms/pair, {threads} threads over pairs {rn:.2f} ms/pair")
        print(f"  throughput vs cv2 with 2 threads: {c2 / rn:.2f}x (rust {threads} threads), {c2 / r1:.2f}x (rust 1 thread); 1 thread vs 1 thread: {c1 / r1:.2f}x")


if __name__ == "__main__":
    main()
