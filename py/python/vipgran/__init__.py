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

__all__ = ["Trajectory", "simulate", "load", "check_config", "DEFAULT_CONFIG", "__version__"]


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

    def __repr__(self) -> str:
        return f"Trajectory({self.frames} frames, {self.particles} rods, dt={self.dt:.3g} s, fps={self.fps:g})"


def _trajectory(d: dict) -> Trajectory:
    return Trajectory(**d)


def load(path: PathLike) -> Trajectory:
    """Reads a trajectory.h5 written by ``vipgran simulate`` (or ``simulate(out=...)``)."""
    return _trajectory(_vipgran.load(os.fspath(path)))


def simulate(config: Union[str, PathLike] = DEFAULT_CONFIG, out: PathLike | None = None,
             resume: bool = False, quiet: bool = True) -> Trajectory:
    """Runs a DEM simulation and returns its trajectory.

    Args:
        config: a path to a TOML configuration, or TOML text (default: the embedded default).
        out: where to write trajectory.h5; by default a temporary file, removed afterwards.
        resume: continue an interrupted ``out`` from its checkpoint instead of replacing it.
        quiet: hide the progress bar.

    Raises:
        ValueError: the configuration is invalid (the message names the key and line) or the
            rods do not fit the box.
    """
    config = os.fspath(config)
    if out is not None:
        return _trajectory(_vipgran.simulate(config, os.fspath(out), resume, quiet))
    with tempfile.TemporaryDirectory(prefix="vipgran-") as tmp:
        return _trajectory(_vipgran.simulate(config, os.path.join(tmp, "trajectory.h5"), False, quiet))


def check_config(config: Union[str, PathLike]) -> str:
    """Validates a configuration (path or TOML text) and returns it resolved, every key filled in."""
    return _vipgran.check_config(os.fspath(config))
