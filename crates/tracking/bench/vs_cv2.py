"""Times cv2 on the frame pair of benches/track.rs: goodFeaturesToTrack (PyTrx settings)
plus forward and backward calcOpticalFlowPyrLK (window 30, maxLevel 2, 10 / 0.03), with 1
and 2 OpenCV threads. Test-only reference (pip install opencv-python-headless numpy).

    python3 crates/tracking/bench/vs_cv2.py
"""
import os
import time

import cv2
import numpy as np

FIX = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "fixtures")


def pair_ms(a, b, repeats=40):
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


def main():
    a = cv2.imread(os.path.join(FIX, "rods_a.png"), cv2.IMREAD_GRAYSCALE)
    b = cv2.imread(os.path.join(FIX, "rods_b.png"), cv2.IMREAD_GRAYSCALE)
    for threads in (1, 2):
        cv2.setNumThreads(threads)
        ms, n = pair_ms(a, b)
        print(f"cv2 {cv2.__version__}, {threads} thread(s): {ms:.2f} ms per pair ({n} corners)")


if __name__ == "__main__":
    main()
