"""How much of each rod the cameras can see: an upper bound on rod-level tracking coverage.

For frames of a trajectory.h5, every rod's projected capsule is rasterised in the bottom
(x, y) and front (x, -z) views at the configured scale, and its *visible share* is the
fraction of its capsule's pixels that no other rod's capsule covers. A tracker that needs
to see a rod's edges cannot measure rods whose visible share is small in every view it
uses, so the shares bound the `coverage` the rods mode can reach (docs/rod-tracking.md).

    python bench/rods-visibility.py out/trajectory.h5 [--frames 0:200:40]

Prints, per frame, the share of rods whose visible share is at least 0.3 / 0.5 / 0.7 / 0.9
in the bottom view, the front view, either view and both views. With `--speed`, instead,
over all the frames: per class of bottom-view visible share, the share of rods in it and
their mean squared in-plane displacement to the next frame over that of their x slice in
the same frame (the profiles' bins; a tracker that measures only well-visible rods is biased
by that ratio) and pooled over the frames, then the first ratio for whole and for partly
visible rods per class of neighbours in the view (centres within one rod length). Needs
numpy and h5py.
"""

import argparse
import tomllib

import h5py
import numpy as np


def capsule_masks(centres, ends, radius, width, height):
    """Per rod (its box, its boolean capsule mask) and the per-pixel count of capsules."""
    count = np.zeros((height, width), np.int32)
    masks = []
    for c, e in zip(centres, ends):
        lo = np.floor(np.minimum(c - e, c + e) - radius - 1).astype(int)
        hi = np.ceil(np.maximum(c - e, c + e) + radius + 2).astype(int)
        x0, y0 = max(lo[0], 0), max(lo[1], 0)
        x1, y1 = min(hi[0], width), min(hi[1], height)
        if x0 >= x1 or y0 >= y1:
            masks.append(None)
            continue
        yy, xx = np.mgrid[y0:y1, x0:x1] + 0.5
        q = np.stack([xx - c[0], yy - c[1]], -1)
        ee = e @ e
        t = np.clip(q @ e / ee, -1, 1) if ee > 1e-12 else np.zeros(q.shape[:2])
        inside = np.linalg.norm(q - t[..., None] * e, axis=-1) <= radius
        count[y0:y1, x0:x1] += inside
        masks.append(((y0, y1, x0, x1), inside))
    return masks, count


def visible_shares(position_mm, axis, view, cam, half_px, radius_px):
    """Each rod's visible share in one view (0 for rods outside the image)."""
    rows = {"bottom": (1, 1.0), "front": (2, -1.0)}[view]
    ppm = cam["px_per_mm"]
    width, height = cam["width_px"], cam["height_px"]
    centre = cam.get("center_px", "auto")
    if centre == "auto":
        centre = [width / 2, height / 2]
    c = np.stack([centre[0] + ppm * position_mm[:, 0], centre[1] + rows[1] * ppm * position_mm[:, rows[0]]], -1)
    e = np.stack([axis[:, 0], rows[1] * axis[:, rows[0]]], -1) * half_px
    masks, count = capsule_masks(c, e, radius_px, width, height)
    shares = np.zeros(len(masks))
    for i, m in enumerate(masks):
        if m is not None and m[1].sum() > 0:
            (y0, y1, x0, x1), inside = m
            shares[i] = (count[y0:y1, x0:x1][inside] == 1).sum() / inside.sum()
    return shares


def speed_by_visibility(f, cfg, frames, slices=8):
    """Per bottom-view visible-share class: share of rods, ⟨d²⟩ over their bin's ⟨d²⟩, the bin
    being their x slice in the same frame (as the profiles bin by phase and slice) or pooled
    over all the frames."""
    rods, cam = cfg["particles"], cfg["camera"]["bottom"]
    half_px = 0.5 * (rods["length_mm"] - rods["diameter_mm"]) * cam["px_per_mm"]
    radius_px = 0.5 * rods["diameter_mm"] * cam["px_per_mm"]
    share, d2, x, crowd, frame = [], [], [], [], []
    for k in frames:
        p = f["particles/position"][k] * 1e3
        step = (f["particles/position"][k + 1] * 1e3 - p)[:, :2] * cam["px_per_mm"]
        share.append(visible_shares(p, f["particles/axis"][k], "bottom", cam, half_px, radius_px))
        d2.append((step**2).sum(1))
        x.append(p[:, 0])
        frame.append(np.full(len(p), k))
        # Rods whose centre is within one rod length of this one's in the view's plane.
        apart = np.linalg.norm(p[:, None, :2] - p[None, :, :2], axis=-1)
        crowd.append((apart < rods["length_mm"]).sum(1) - 1)
    share, d2, x, crowd, frame = (np.concatenate(v) for v in (share, d2, x, crowd, frame))
    slice_of = np.digitize(x, np.linspace(x.min(), x.max(), slices + 1)[1:-1])

    def relative_to(bins):
        out = np.empty_like(d2)
        for b in np.unique(bins):
            out[bins == b] = d2[bins == b] / d2[bins == b].mean()
        return out

    in_frame, pooled = relative_to(slice_of * (frame.max() + 1) + frame), relative_to(slice_of)
    for lo, hi in [(0, 0.1), (0.1, 0.3), (0.3, 0.5), (0.5, 0.7), (0.7, 0.9), (0.9, 1.01)]:
        m = (share >= lo) & (share < hi)
        print(
            f"visible share {lo:.1f}-{min(hi, 1):.1f}: {m.mean():.3f} of the rods, <d2> / their slice's in the "
            f"frame {in_frame[m].mean():.3f}, over all the frames {pooled[m].mean():.3f}"
        )
    # Whether the ratio is that of the surroundings: whole (share >= 0.9) and partly visible
    # (0.1-0.9) rods with as many neighbours in the view (centres within one rod length).
    whole, part = share >= 0.9, (share >= 0.1) & (share < 0.9)
    for lo, hi in [(0, 2), (2, 4), (4, 7), (7, 1000)]:
        m = (crowd >= lo) & (crowd < hi)
        ratio = lambda sel: f"{in_frame[m & sel].mean():.3f}" if (m & sel).any() else "-"
        print(
            f"{lo}-{min(hi, 999)} neighbours within one length: {m.mean():.3f} of the rods, <d2> / slice's in the "
            f"frame {in_frame[m].mean():.3f}; whole {ratio(whole)} ({(m & whole).sum()}), partly visible {ratio(part)}"
        )


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("trajectory")
    ap.add_argument("--frames", default="0:200:40", help="start:stop:step (default 0:200:40)")
    ap.add_argument("--speed", action="store_true", help="displacement by visible share instead")
    args = ap.parse_args()
    f = h5py.File(args.trajectory, "r")
    cfg = tomllib.loads(f.attrs["config_toml"])
    rods = cfg["particles"]
    start, stop, step = (int(v) for v in args.frames.split(":"))
    if args.speed:
        speed_by_visibility(f, cfg, range(start, min(stop, f["particles/position"].shape[0] - 1), step))
        return
    for k in range(start, min(stop, f["particles/position"].shape[0]), step):
        p = f["particles/position"][k] * 1e3
        a = f["particles/axis"][k]
        shares = {}
        for view in ("bottom", "front"):
            cam = cfg["camera"][view]
            half_px = 0.5 * (rods["length_mm"] - rods["diameter_mm"]) * cam["px_per_mm"]
            shares[view] = visible_shares(p, a, view, cam, half_px, 0.5 * rods["diameter_mm"] * cam["px_per_mm"])
        b, fr = shares["bottom"], shares["front"]
        for th in (0.3, 0.5, 0.7, 0.9):
            print(
                f"frame {k:4}, visible >= {th}: bottom {np.mean(b >= th):.3f}, front {np.mean(fr >= th):.3f}, "
                f"either {np.mean(np.maximum(b, fr) >= th):.3f}, both {np.mean(np.minimum(b, fr) >= th):.3f}"
            )


if __name__ == "__main__":
    main()
