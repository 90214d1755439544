"""Tracker throughput of vipgran's `tracking` against cv2 on the same frames, each side in
its best arrangement on this machine's cores, and the ratio.

The work per frame pair is the paper's sparse tracking on the frames of benches/track.rs
(the `rods` fixture, 1024 x 900, 367 rods), as the sequence a, b, a, b, ... paired in order:
goodFeaturesToTrack (PyTrx settings) plus forward and backward calcOpticalFlowPyrLK
(window 30, maxLevel 2, 10 / 0.03) and the backtracking test. cv2 is timed over `PAIRS`
pairs in two arrangements:
  * one pair at a time with cv2.setNumThreads(2) (OpenCV parallelises inside a pair);
  * two pairs at a time with cv2.setNumThreads(1), one per Python thread (cv2 releases the
    GIL), i.e. one pair per core;
and its best arrangement is the faster of the two. vipgran is timed by
`examples/pair_timing.rs` on the same pairs: one pair on one thread, track_sparse_pairs
parallel over the pairs on all threads, and two SparseSequence halves of the sequence at
once, one thread each (each frame's pyramid serving both of its pairs); its best
arrangement is the faster of the last two. The machine may be shared, so the arrangements
are measured in alternating rounds and medians over rounds are compared. Test-only reference (pip install opencv-python-headless numpy).

    cargo build --release -p tracking --example pair_timing
    python3 crates/tracking/bench/vs_cv2.py [rounds]

PAIR_TIMING=path/to/pair_timing times another build of the example instead (e.g. an older
commit's, for a before/after comparison against cv2 in the same conditions).
"""
import os
import re
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

import cv2
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
FIX = os.path.join(HERE, "..", "tests", "fixtures")
PAIRS = 16
THREADS = 2


def find_example():
    d = os.path.abspath(HERE)
    while d != "/":
        exe = os.path.join(d, "target", "release", "examples", "pair_timing")
        if os.path.exists(exe):
            return exe
        d = os.path.dirname(d)
    sys.exit("build it first: cargo build --release -p tracking --example pair_timing")


def track_pair(pair):
    a, b = pair
    crit = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 10, 0.03)
    lk = dict(winSize=(30, 30), maxLevel=2, criteria=crit)
    p0 = cv2.goodFeaturesToTrack(a, 50000, 0.1, 5.0, blockSize=3)
    p1, _, _ = cv2.calcOpticalFlowPyrLK(a, b, p0, None, **lk)
    p0r, _, _ = cv2.calcOpticalFlowPyrLK(b, a, p1, None, **lk)
    d = np.sqrt(((p0 - p0r) ** 2).sum(-1)).ravel()
    return len(p0[d < 10.0])


def cv2_ms(pairs, cv_threads, at_once):
    """Wall milliseconds per pair over `pairs`, `at_once` pairs concurrently."""
    cv2.setNumThreads(cv_threads)
    t0 = time.perf_counter()
    if at_once == 1:
        for p in pairs:
            track_pair(p)
    else:
        with ThreadPoolExecutor(at_once) as pool:
            list(pool.map(track_pair, pairs))
    return 1000 * (time.perf_counter() - t0) / len(pairs)


def rust_ms(exe):
    out = subprocess.run([exe, str(PAIRS), "9"], check=True, capture_output=True, text=True).stdout
    one = float(re.search(r"rust, 1 thread: ([\d.]+) ms", out).group(1))
    many = re.search(r"rust, (\d+) threads over \d+ pairs: ([\d.]+) ms", out)
    # Builds from before SparseSequence do not time it.
    seqs = re.search(r"rust, 2 sequences at once, 1 thread each: ([\d.]+) ms", out)
    return one, float(many.group(2)), int(many.group(1)), float(seqs.group(1)) if seqs else float("nan")


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    exe = os.environ.get("PAIR_TIMING") or find_example()
    a = cv2.imread(os.path.join(FIX, "rods_a.png"), cv2.IMREAD_GRAYSCALE)
    b = cv2.imread(os.path.join(FIX, "rods_b.png"), cv2.IMREAD_GRAYSCALE)
    frames = [a if k % 2 == 0 else b for k in range(PAIRS + 1)]
    pairs = list(zip(frames, frames[1:]))
    kept = track_pair(pairs[0])
    rows = []
    for r in range(rounds):
        c1 = cv2_ms(pairs[: PAIRS // 2], 1, 1)
        c2 = cv2_ms(pairs, THREADS, 1)
        cp = cv2_ms(pairs, 1, THREADS)
        r1, rn, threads, rs = rust_ms(exe)
        rows.append((c1, c2, cp, r1, rn, rs))
        print(
            f"round {r}: cv2 {c1:.1f} ms/pair (1 thread), {c2:.1f} ({THREADS} threads on one pair), "
            f"{cp:.1f} ({THREADS} pairs at once, 1 thread each) | vipgran {r1:.1f} (1 thread), "
            f"{rn:.1f} ({threads} threads over pairs), {rs:.1f} (2 sequences at once)",
            flush=True,
        )
    c1, c2, cp, r1, rn, rs = np.median(np.array(rows), axis=0)
    best = min(c2, cp)
    how = f"{THREADS} threads on one pair" if c2 <= cp else f"{THREADS} pairs at once, 1 thread each"
    ours = rs if rs < rn else rn
    our_how = "2 sequences at once" if rs < rn else f"{threads} threads over pairs"
    print(f"median of {rounds} rounds, {PAIRS} pairs, {kept} tracks kept by cv2 {cv2.__version__}:")
    print(f"  cv2      1 thread {c1:.2f} ms/pair; {THREADS} threads on one pair {c2:.2f}; "
          f"{THREADS} pairs at once, 1 thread each {cp:.2f}")
    print(f"  vipgran  1 thread {r1:.2f} ms/pair; {threads} threads over pairs {rn:.2f}; "
          f"2 sequences at once, 1 thread each {rs:.2f}")
    print(f"  throughput, vipgran's best ({our_how}, {ours:.2f} ms/pair) vs cv2's best ({how}, "
          f"{best:.2f} ms/pair): {best / ours:.2f}x; 1 thread vs 1 thread: {c1 / r1:.2f}x")


if __name__ == "__main__":
    main()
