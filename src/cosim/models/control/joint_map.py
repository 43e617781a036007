"""The R^1 -> R^n map from a steer angle to joint set values (source paper, section 2.3).

Built once at initialisation: an inverse-kinematics function ``ik(steer) -> n joint
angles`` (rad; the arms' kinematics on the handlebar, provided by the rider body model)
is sampled on a uniform steer grid, and a cubic spline through the samples (not-a-knot,
C2) is tabulated per interval; at run time one interval's cubic is evaluated per joint
by a compiled kernel (:func:`evaluate_map`, written into the caller's array). Outside
the sampled range the end values are held (the controller's steer limit keeps it
inside), or, with ``extrapolate``, continued along the end tangents: a steer command
beyond the arms' reach is then a set posture beyond the grips, which the joint
actuators turn into more torque on the bars (an impedance set point, not a posture the
hands reach).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence

import numpy as np

from cosim.models.mbs.jit import njit

__all__ = ["SteerJointMap", "evaluate_map"]

log = logging.getLogger(__name__)

#: rows of the end table of :func:`evaluate_map`: the values at the lower and upper end
#: of the sampled range, and the end tangents there
END_LO, END_HI, SLOPE_LO, SLOPE_HI = range(4)


@njit
def evaluate_map(steer: float, limits: np.ndarray, grid: np.ndarray, coef: np.ndarray,
                 ends: np.ndarray, out: np.ndarray) -> bool:
    """Joint set values (rad) at ``steer`` (rad) into ``out`` (n); False (``out``
    untouched) for a NaN steer. ``limits``: steer_min, steer_max, grid step (rad) and
    extrapolate (1.0) or hold the ends (0.0); ``grid``: the steer samples (rad);
    ``coef`` (intervals x 4 x n): each interval's cubic in (steer - grid[i]), highest
    power first; ``ends`` (4 x n): rows ``END_LO``, ``END_HI``, ``SLOPE_LO``,
    ``SLOPE_HI``."""
    steer_min, steer_max, h, extrapolate = limits[0], limits[1], limits[2], limits[3]
    n = out.shape[0]
    if steer <= steer_min or steer >= steer_max:
        low = steer <= steer_min
        end = ends[END_LO] if low else ends[END_HI]
        if extrapolate != 0.0:
            dh = steer - (steer_min if low else steer_max)
            slope = ends[SLOPE_LO] if low else ends[SLOPE_HI]
            for j in range(n):
                out[j] = end[j] + slope[j] * dh
        else:
            for j in range(n):
                out[j] = end[j]
        return True
    if steer != steer:
        return False
    i = int((steer - steer_min) / h)
    if i >= coef.shape[0]:
        i = coef.shape[0] - 1
    t = steer - grid[i]
    c = coef[i]
    for j in range(n):
        out[j] = ((c[0, j] * t + c[1, j]) * t + c[2, j]) * t + c[3, j]
    return True


class SteerJointMap:
    """Steer angle (rad, positive left) -> joint set values (rad) in ``names`` order."""

    def __init__(self, names: Sequence[str], steer: Sequence[float], values: np.ndarray,
                 extrapolate: bool = False):
        from scipy.interpolate import CubicSpline

        grid = np.asarray(steer, dtype=float)
        vals = np.asarray(values, dtype=float).reshape(grid.size, -1)
        if vals.shape[1] != len(names):
            raise ValueError(f"IK returned {vals.shape[1]} joint values for {len(names)} "
                             f"names ({', '.join(names)})")
        if grid.size < 4 or np.any(np.diff(grid) <= 0.0):
            raise ValueError("steer grid needs at least 4 increasing samples")
        if not np.all(np.isfinite(vals)):
            bad = grid[~np.all(np.isfinite(vals), axis=1)]
            raise ValueError(f"IK gave non-finite joint values at steer {bad.tolist()} rad")
        self.names = tuple(names)
        self.steer_min, self.steer_max = float(grid[0]), float(grid[-1])
        h = float(grid[1] - grid[0])
        if not np.allclose(np.diff(grid), h, rtol=1e-9, atol=0.0):
            raise ValueError("steer grid must be uniform")
        self.extrapolate = bool(extrapolate)
        c = CubicSpline(grid, vals, axis=0).c  # (4, m-1, n), power basis in (x - x_i)
        hm = self.steer_max - float(grid[-2])
        slope_hi = 3.0 * c[0, -1, :] * hm * hm + 2.0 * c[1, -1, :] * hm + c[2, -1, :]
        #: the kernel's tables (see :func:`evaluate_map`)
        self._limits = np.array([self.steer_min, self.steer_max, h, float(self.extrapolate)])
        self._grid = np.ascontiguousarray(grid)
        self._coef = np.ascontiguousarray(c.transpose(1, 0, 2))
        self._ends = np.ascontiguousarray(np.stack([vals[0], vals[-1], c[2, 0, :], slope_hi]))

    @classmethod
    def from_ik(cls, ik: Callable[[float], Sequence[float]], names: Sequence[str],
                steer_range: tuple[float, float] = (-0.6, 0.6),
                n_samples: int = 49, extrapolate: bool = False) -> SteerJointMap:
        """Sample ``ik`` on ``n_samples`` uniform steer angles over ``steer_range`` (rad)."""
        grid = np.linspace(steer_range[0], steer_range[1], n_samples)
        values = np.array([np.asarray(ik(float(d)), dtype=float).ravel() for d in grid])
        log.debug("steer joint map: %d joints, %d samples over [%g, %g] rad", len(names),
                  n_samples, steer_range[0], steer_range[1])
        return cls(names, grid, values, extrapolate)

    def __call__(self, steer: float) -> list[float]:
        """Joint set values (rad) for a steer angle (rad)."""
        out = np.empty(len(self.names))
        self.into(steer, out)
        return out.tolist()

    def into(self, steer: float, out: np.ndarray) -> None:
        """Joint set values (rad) for a steer angle (rad) into ``out`` (float64, one slot
        per joint, e.g. a view of an FMU's output array)."""
        if not evaluate_map(steer, self._limits, self._grid, self._coef, self._ends, out):
            raise ValueError("steer command is NaN (a non-finite controller input: roll, "
                             "roll rate, steer or the preview signals)")

    def derivative(self, steer: float) -> list[float]:
        """d(joint values)/d(steer) (rad/rad); outside the sampled range zero, or the end
        tangent with ``extrapolate``."""
        if math.isnan(steer):
            return [0.0] * len(self.names)
        if steer <= self.steer_min or steer >= self.steer_max:
            if not self.extrapolate:
                return [0.0] * len(self.names)
            return self._ends[SLOPE_LO if steer <= self.steer_min else SLOPE_HI].tolist()
        i = min(int((steer - self.steer_min) / self._limits[2]), len(self._coef) - 1)
        t = steer - float(self._grid[i])
        c3, c2, c1 = (row.tolist() for row in self._coef[i, :3])
        return [(3.0 * a * t + 2.0 * b) * t + c for a, b, c in zip(c3, c2, c1, strict=True)]
