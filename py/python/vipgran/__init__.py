"""vipgran: density and velocity profiles of dense granular gases from high-speed footage,
validated on simulated and rendered ensembles (Puzyrev et al., Sci. Rep. 2021).

numpy arrays in and out; long calls release the GIL. Units are SI, as in trajectory.h5.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass, field
from typing import Union

import numpy as np

from . import _vipgran

__version__: str = _vipgran.__version__
DEFAULT_CONFIG: str = _vipgran.DEFAULT_CONFIG

PathLike = Union[str, "os.PathLike[str]"]

__all__ = ["Trajectory", "simulate", "load", "export", "check_config", "DEFAULT_CONFIG", "__version__"]


@dataclass
class Trajectory:
    """A simulated ensemble, frame by frame (SI units).

    Attributes:
        time: [F] seconds since the start of the warm-up.
        position: [F, N, 3] rod centres, m.
        axis: [F, N, 3] unit vectors along the rods.
        velocity: [F, N, 3] m/s.
        angular_velocity: [F, N, 3] rad/s.
        piston_x: [F, 2] inner faces of the left and right pistons, m.
        config: the resolved configuration (TOML text).
        dt: integration time step, s.
        fps: frames per second.
        frequency_hz: piston frequency.
        path: the trajectory.h5 it was read from (may be a removed temporary file).
    """

    time: np.ndarray
    position: np.ndarray
    axis: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray
    piston_x: np.ndarray
    config: str
    dt: float
    fps: float
    frequency_hz: float
    path: str = field(default="")

    @property
    def frames(self) -> int:
        """Number of frames F."""
        return int(self.time.shape[0])

    @property
    def particles(self) -> int:
        """Number of rods N."""
        return int(self.position.shape[1])

    @property
    def frames_per_period(self) -> int:
        """Frames per excitation period (60 at 900 fps and 15 Hz)."""
        return int(round(self.fps / self.frequency_hz))

    def to_xyz(self, path: PathLike) -> int:
        """Writes every frame into one extended XYZ file, frame after frame, which OVITO opens
        as an animation of spherocylinders (orientation quaternion, aspherical shape, velocity,
        angular velocity; SI units). Returns the number of frames written."""
        return _vipgran.write_xyz(os.fspath(path), self.config, self.time, self.piston_x, self.position,
                                  self.axis, self.velocity, self.angular_velocity)

    def __repr__(self) -> str:
        return f"Trajectory({self.frames} frames, {self.particles} rods, dt={self.dt:.3g} s, fps={self.fps:g})"


def _trajectory(d: dict) -> Trajectory:
    return Trajectory(**d)


def load(path: PathLike) -> Trajectory:
    """Reads a trajectory.h5 written by ``vipgran simulate`` (or ``simulate(out=...)``)."""
    return _trajectory(_vipgran.load(os.fspath(path)))


def simulate(config: Union[str, PathLike] = DEFAULT_CONFIG, out: PathLike | None = None,
             resume: bool = False, quiet: bool = True, threads: int | None = None) -> Trajectory:
    """Runs a DEM simulation and returns its trajectory.

    Args:
        config: a path to a TOML configuration, or TOML text (default: the embedded default).
        out: where to write trajectory.h5; by default a temporary file, removed afterwards.
        resume: continue an interrupted ``out`` from its checkpoint instead of replacing it.
        quiet: hide the progress bar.
        threads: threads of the frictionless steps (default: all cores from 2,000 rods on,
            else one); the trajectory is bitwise the same for any number.

    Raises:
        ValueError: the configuration is invalid (the message names the key and line) or the
            rods do not fit the box.
    """
    config = os.fspath(config)
    if out is not None:
        return _trajectory(_vipgran.simulate(config, os.fspath(out), resume, quiet, threads))
    with tempfile.TemporaryDirectory(prefix="vipgran-") as tmp:
        return _trajectory(_vipgran.simulate(config, os.path.join(tmp, "trajectory.h5"), False, quiet, threads))


def export(trajectory: PathLike, out: PathLike, format: str = "xyz", frames: str | None = None) -> int:
    """Writes a trajectory.h5's frames for viewers, one file per frame in folder ``out``:
    ``format="xyz"``: extended XYZ that OVITO reads as spherocylinders (orientation quaternion,
    aspherical shape, velocity, angular velocity); ``"vtk"``: legacy VTK polydata for ParaView
    (centres with axis, velocity and angular velocity vectors). ``frames``: "A:B". SI units.
    Returns the number of frames written."""
    return _vipgran.export(os.fspath(trajectory), os.fspath(out), format, frames)


def check_config(config: Union[str, PathLike]) -> str:
    """Validates a configuration (path or TOML text) and returns it resolved, every key filled in."""
    return _vipgran.check_config(os.fspath(config))


def _overrides(prefix: str, keys: dict) -> list[str]:
    out = []
    for k, v in keys.items():
        if isinstance(v, bool):
            v = "true" if v else "false"
        elif isinstance(v, str):
            v = '"' + v.replace('"', '\\"') + '"'
        elif isinstance(v, (list, tuple)):
            v = "[" + ", ".join(str(x) for x in v) + "]"
        out.append(f"{prefix}{k}={v}")
    return out


def render(trajectory: Trajectory, frame: int, view: str = "bottom", **camera) -> np.ndarray:
    """Renders frame ``frame`` of ``trajectory`` as the back-lit ``view`` camera ("bottom" or
    "front") sees it: a [H, W] uint8 image.

    Keyword arguments override the camera keys of the trajectory's config, e.g.
    ``noise_sigma=0, blur_sigma_px=0.5, width_px=512`` (see README, ``[camera.bottom]``).
    """
    if not 0 <= frame < trajectory.frames:
        raise ValueError(f"frame {frame} out of range (0..{trajectory.frames})")
    return _vipgran.render_snapshot(
        trajectory.config, float(trajectory.time[frame]), [float(x) for x in trajectory.piston_x[frame]],
        np.ascontiguousarray(trajectory.position[frame]), np.ascontiguousarray(trajectory.axis[frame]),
        np.ascontiguousarray(trajectory.velocity[frame]), np.ascontiguousarray(trajectory.angular_velocity[frame]),
        int(frame), view, _overrides(f"camera.{view}.", camera))


def camera_toml(config: Union[str, PathLike] = DEFAULT_CONFIG, views=("bottom", "front")) -> str:
    """The camera.toml text of a simulation config's cameras (what ``vipgran render`` writes)."""
    return _vipgran.camera_toml(os.fspath(config), list(views))


def shadow_density(frames: np.ndarray, camera: Union[str, PathLike], view: str = "bottom",
                   threshold: Union[str, float] = "otsu", slice_px: float = 34.0,
                   estimator: str = "overlap", single_area_px: float | None = None,
                   length_mm: float = 3.0, diameter_mm: float = 1.0) -> dict:
    """Phase-averaged shadow-density profiles of one view (paper, Fig. 3).

    Args:
        frames: [F, H, W] uint8 or uint16 (thresholded at 16 bit), frame 0 at the camera's
            ``phase_deg``.
        camera: camera.toml path or text (see ``camera_toml``).
        threshold: "otsu" or a grey level (shadow is darker).
        slice_px: slice width d' along x, px.
        estimator: "overlap" (n = -(A/a1) ln(1 - s)) or "linear" (the paper's).
        single_area_px: the single-rod shadow area; None estimates it from isolated blobs.

    Returns a dict: ``x_mm`` [S], ``edges_mm`` [S+1], ``density``, ``density_std``, ``count``,
    ``density_linear``, ``density_overlap`` [P, S] (P = frames per period), ``single_area_px``.
    """
    frames = np.ascontiguousarray(frames)
    if frames.dtype not in (np.uint8, np.uint16):
        raise ValueError(f"frames must be uint8 or uint16 grey levels, got {frames.dtype}")
    if frames.ndim != 3:
        raise ValueError(f"frames must be [F, H, W], got shape {frames.shape}")
    camera = os.fspath(camera)
    text = open(camera).read() if os.path.exists(camera) else camera
    keys = {"slice_px": float(slice_px), "estimator": estimator,
            "threshold": threshold if isinstance(threshold, str) else float(threshold)}
    if single_area_px is not None:
        keys["single_area_px"] = float(single_area_px)
    return _vipgran.shadow_density(frames, text, view, _overrides("density.", keys), float(length_mm), float(diameter_mm))


def good_features(img: np.ndarray, max_corners: int = 50000, quality: float = 0.1, min_distance: float = 5.0,
                  block_size: int = 3, mask: np.ndarray | None = None) -> np.ndarray:
    """Shi-Tomasi corners of a uint8 image: [K, 2] float32 (x, y), the same as
    ``cv2.goodFeaturesToTrack(img, max_corners, quality, min_distance, mask=mask, blockSize=block_size)``."""
    return _vipgran.good_features(np.asarray(img, dtype=np.uint8), max_corners, quality, min_distance, block_size,
                                  None if mask is None else np.asarray(mask, dtype=np.uint8))


def lk(img0: np.ndarray, img1: np.ndarray, points: np.ndarray, window_px: int = 30, max_level: int = 2,
       iterations: int = 10, eps: float = 0.03, min_eig: float = 1e-4):
    """Pyramidal Lucas-Kanade from ``img0`` to ``img1``: (points1 [K, 2] float32, status [K] uint8,
    error [K] float32), the same as ``cv2.calcOpticalFlowPyrLK`` with ``winSize=(window_px, window_px)``,
    ``maxLevel``, criteria COUNT|EPS (iterations, eps) and ``minEigThreshold``."""
    pts = np.ascontiguousarray(np.asarray(points, dtype=np.float32).reshape(-1, 2))
    return _vipgran.lk(np.asarray(img0, dtype=np.uint8), np.asarray(img1, dtype=np.uint8), pts,
                       window_px, max_level, iterations, eps, min_eig)


def track_sparse(img0: np.ndarray, img1: np.ndarray, window_px: int = 30, backtrack_px: float = 10.0,
                 max_level: int = 2, iterations: int = 10, eps: float = 0.03, min_eig: float = 1e-4,
                 max_corners: int = 50000, quality: float = 0.1, min_distance: float = 5.0, block_size: int = 3,
                 equalize: str | None = None, mask: np.ndarray | None = None) -> dict:
    """Sparse feature tracking as PyTrx's calcSparseVelocity (the paper's tracker): Shi-Tomasi
    corners of ``img0`` tracked forward to ``img1`` and back; the points that come back closer
    than ``backtrack_px`` are kept. ``equalize``: None, "pil" (PyTrx) or "opencv".

    Returns {"p0": [K, 2], "p1": [K, 2], "backtrack_error": [K]} (float32, pixels).
    """
    return _vipgran.track_sparse(np.asarray(img0, dtype=np.uint8), np.asarray(img1, dtype=np.uint8), window_px,
                                 float(backtrack_px), max_level, iterations, eps, min_eig, max_corners, quality,
                                 min_distance, block_size, equalize,
                                 None if mask is None else np.asarray(mask, dtype=np.uint8))


def track_dense(img0: np.ndarray, img1: np.ndarray, grid_px: int = 20, template_px: int = 10, search_px: int = 50,
                min_correlation: float = 0.8, min_peak_ratio: float = 1.0, mask: np.ndarray | None = None) -> dict:
    """Dense displacements by window cross-correlation (PyTrx's calcDenseVelocity method,
    TM_CCORR_NORMED, without its defects): a ``template_px`` template of ``img0`` centred on
    each grid point (spacing ``grid_px``) searched in a ``search_px`` window of ``img1``,
    the peak refined by a 3-point Gaussian fit; points whose window would leave the image,
    whose peak lies on the search border, or below ``min_correlation`` / ``min_peak_ratio``
    are dropped.

    Returns {"p0", "p1": [K, 2] float32, "correlation", "peak_ratio": [K] float32}.
    """
    return _vipgran.track_dense(np.asarray(img0, dtype=np.uint8), np.asarray(img1, dtype=np.uint8), grid_px,
                                template_px, search_px, float(min_correlation), float(min_peak_ratio),
                                None if mask is None else np.asarray(mask, dtype=np.uint8))


__all__ += ["render", "camera_toml", "shadow_density", "good_features", "lk", "track_sparse", "track_dense"]


def run(config: Union[str, PathLike, None] = None, out: PathLike = "out", keep_frames: bool = False,
        calibrate: bool = False, quiet: bool = True) -> dict:
    """The end-to-end pipeline (``vipgran run``): simulate, render both views, analyse density
    and velocity, compare with truth; writes trajectory.h5, profiles.h5, figures/, metrics.json
    and report.html into ``out``. ``config``: a path or TOML text, None for the embedded default.
    ``calibrate`` also runs the tracking-parameter grid against truth (``out/calibration``).

    Returns the metrics (as in metrics.json).
    """
    import json
    cfg = None if config is None else os.fspath(config)
    return json.loads(_vipgran.run(cfg, os.fspath(out), keep_frames, calibrate, quiet))


@dataclass
class Profiles:
    """A profiles.h5 / density.h5 / velocity.h5 file: ``arrays`` by dataset path
    (e.g. ``"bottom/density"`` [P, S], ``"x_mm"`` [S]) and the root ``attrs`` (every analysis
    parameter). Index it like a dict: ``p["truth/density"]``."""

    arrays: dict
    attrs: dict

    def __getitem__(self, name: str) -> np.ndarray:
        return self.arrays[name]

    def __contains__(self, name: str) -> bool:
        return name in self.arrays

    def keys(self):
        return self.arrays.keys()


def load_profiles(path: PathLike) -> Profiles:
    """Reads profiles.h5 (or density.h5, velocity.h5, truth.h5) into numpy arrays."""
    arrays, attrs = _vipgran.load_profiles(os.fspath(path))
    return Profiles(arrays, attrs)


def truth_profiles(trajectory: Union[Trajectory, PathLike], slice_px: float = 34.0) -> dict:
    """Ground-truth profiles of a simulation with the analysis' slices (``slice_px`` at the
    bottom camera's scale) and phase bins: ``density`` (rod centres), ``density_spread`` (rods
    spread over their shadow's x-extent) [P, S] in 1/mm, ``vx``, ``vy``, ``vz`` (cm/s),
    ``v2_x``, ``v2_y``, ``v2_z``, ``et`` ((cm/s)²), ``count``, ``x_mm``, ``edges_mm``.

    ``trajectory``: a trajectory.h5 path, or a Trajectory loaded from (or simulated into) one.
    """
    path = trajectory.path if isinstance(trajectory, Trajectory) else os.fspath(trajectory)
    if not path or not os.path.exists(path):
        raise ValueError("truth_profiles needs a trajectory.h5 on disk: simulate(..., out=path) or load(path)")
    return _vipgran.truth_profiles(path, [f"density.slice_px={float(slice_px)}"])


def velocity_profiles(frames: np.ndarray, camera: Union[str, PathLike], view: str = "bottom",
                      window_px: int = 30, backtrack_px: float = 10.0, equalize: bool = False,
                      slice_px: float = 34.0, max_level: int = 2, mode: str = "sparse",
                      length_mm: float = 3.0, diameter_mm: float = 1.0, blur_sigma_px: float = 1.0) -> dict:
    """Velocity profiles of one view from consecutive frames (paper, Figs. 6 and 8): every pair
    k → k+1 tracked with ``track_sparse`` (``mode="sparse"``, the paper's method) or the rods
    followed through the frames with rod-level tracking (``mode="rods"``: velocities of the
    rods' centres, for rods ``length_mm`` x ``diameter_mm`` filmed with an optical blur of
    ``blur_sigma_px``); binned by phase (k mod frames per period) and x slice of the feature
    or rod centre at frame k; those outside the momentary container dropped.

    Returns ``x_mm`` [S] and [P, S] arrays ``count``, ``vx``, ``v_perp`` (cm/s), ``v2_x``,
    ``v2_perp`` ((cm/s)²; perp is y for the bottom view, z for the front view), ``temperature_x``,
    ``temperature_perp`` (⟨v²⟩ − ⟨v⟩²), with NaN where
    a bin has no feature; and ``pairs``, ``features``. Rods mode: ``count`` counts rod links,
    and ``omega2`` [P, S] is the mean squared in-plane angular velocity ((rad/s)², rods seen
    end-on left out), ``omega_count`` the links it averages.
    """
    frames = np.ascontiguousarray(frames)
    if frames.dtype not in (np.uint8, np.uint16):
        raise ValueError(f"frames must be uint8 or uint16 grey levels, got {frames.dtype}")
    if frames.ndim != 3:
        raise ValueError(f"frames must be [F, H, W], got shape {frames.shape}")
    camera = os.fspath(camera)
    text = open(camera).read() if os.path.exists(camera) else camera
    if mode not in ("sparse", "dense", "rods"):
        raise ValueError(f"mode must be 'sparse', 'dense' or 'rods', got {mode!r}")
    keys = _overrides("velocity.", {"window_px": int(window_px), "backtrack_px": float(backtrack_px),
                                    "equalize": bool(equalize), "max_level": int(max_level), "mode": mode,
                                    "rods_blur_sigma_px": float(blur_sigma_px)})
    keys += _overrides("particles.", {"length_mm": float(length_mm), "diameter_mm": float(diameter_mm)})
    keys += _overrides("density.", {"slice_px": float(slice_px)})
    return _vipgran.velocity_profiles(frames, text, view, keys)


__all__ += ["run", "Profiles", "load_profiles", "truth_profiles", "velocity_profiles"]


def track_rods(a: np.ndarray, b: np.ndarray, length_mm: float = 3.0, diameter_mm: float = 1.0,
               px_per_mm: float = 20.0, blur_sigma_px: float = 1.0, mask: np.ndarray | None = None) -> dict:
    """Rod-level tracking of one frame pair: the rods of ``a`` (``length_mm`` tip to tip,
    ``diameter_mm`` thick, filmed at ``px_per_mm``) are found by fitting projected capsules to
    the shadows, refitted in ``b``, and every rod measured in both is returned. Rods are fitted
    only where ``mask`` is non-zero. A rod's centre is the midpoint of its projected axis, so
    spinning rods read no velocity.

    Returns {"p0", "p1": [K, 2] float64 (col, row of each rod's centre in a and in b),
    "theta0", "theta1": [K] in-plane angles (rad, mod π), "length_px": [K] projected shadow
    length in a (tip to tip), "resolved": [K] bool (no other shadow touches it in either)}.
    """
    m = None if mask is None else np.ascontiguousarray(mask, dtype=np.uint8)
    return _vipgran.track_rods(np.ascontiguousarray(a, dtype=np.uint8), np.ascontiguousarray(b, dtype=np.uint8),
                               float(length_mm), float(diameter_mm), float(px_per_mm), float(blur_sigma_px), m)


def track_rods_sequence(frames: np.ndarray, length_mm: float = 3.0, diameter_mm: float = 1.0,
                        px_per_mm: float = 20.0, blur_sigma_px: float = 1.0, mask: np.ndarray | None = None) -> dict:
    """Rod tracks through ``frames`` [F, H, W] (uint8), as :func:`track_rods` but following each
    rod from frame to frame with its predicted motion.

    Returns every rod of every frame as flat arrays: "frame", "id" [M] int64, "centre" [M, 2]
    (col, row), "theta" [M] rad, "length_px" [M], "measured", "resolved", "end_on" [M] bool,
    and "frames". A track is the rows of one id; two consecutive measured rows of an id are a
    link (its velocity is their centre difference times the frame rate).
    """
    frames = np.ascontiguousarray(frames)
    if frames.dtype not in (np.uint8, np.uint16):
        raise ValueError(f"frames must be uint8 or uint16 grey levels, got {frames.dtype}")
    if frames.ndim != 3:
        raise ValueError(f"frames must be [F, H, W], got shape {frames.shape}")
    m = None if mask is None else np.ascontiguousarray(mask, dtype=np.uint8)
    return _vipgran.track_rods_sequence(frames, float(length_mm), float(diameter_mm), float(px_per_mm),
                                        float(blur_sigma_px), m)


__all__ += ["track_rods", "track_rods_sequence"]


def _sweep_task(out: str, k: int) -> str:
    """One case of a sweep (a Dask task): "skipped", "finished", "busy: <holder>" or "failed: <error>"."""
    return _vipgran.sweep_case(out, k)


def sweep(spec: Union[str, PathLike], out: PathLike, client=None, jobs: int = 1):
    """Runs a parameter sweep (SWEEP.toml, as `vipgran sweep`) into folder `out`.

    spec: a SWEEP.toml path, or its text. With a `dask.distributed.Client` (a LocalCluster,
    or dask-jobqueue's SLURMCluster on a cluster) every case is one task; without one the
    cases run here, `jobs` at a time. Finished cases are skipped, killed ones resume; a
    failing case is recorded and the others go on. Returns the collected table (sweep.csv's
    columns): a pandas DataFrame where pandas is installed, else a list of dicts.
    """
    out = os.fspath(out)
    names = _vipgran.sweep_prepare(os.fspath(spec), out)
    if client is not None:
        client.gather(client.map(_sweep_task, [out] * len(names), range(len(names)), pure=False))
    else:
        from concurrent.futures import ThreadPoolExecutor

        with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
            list(pool.map(lambda k: _sweep_task(out, k), range(len(names))))
    rows = _vipgran.sweep_collect(out)
    try:
        import pandas
    except ImportError:
        return rows
    return pandas.DataFrame(rows)


__all__ += ["sweep"]
