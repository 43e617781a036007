"""Closest point on a centre-line: arc length and signed lateral offset of a point.

For a point p (m, world x-y) the closest centre-line point c(s) satisfies
f(s) = (p - c(s)) . t(s) = 0 with t the unit tangent; f'(s) = -(1 - kappa d), d the
signed lateral offset (p - c) . n, n = (-sin psi, cos psi) the left normal. Newton's
method on f (compiled: :func:`.kernels.newton`) from a warm start (the previous s)
converges in one to three iterations at vehicle speeds; a coarse search over the
centre-line grid, global or in a window around the warm start, gives the start when
there is none or when Newton fails. The window keeps the answer on the current lap of
a turn that overlaps itself (a held circle).
"""

from __future__ import annotations

import functools
import logging
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from cosim.models.road import kernels as kn
from cosim.models.road.geometry import Centreline
from cosim.models.road.kernels import newton, warm_projection

__all__ = ["ProjectionParams", "Projection", "project"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class ProjectionParams:
    """Closest-point search settings.

    ``window`` (m): half-width of the coarse search around the warm start and the
    largest accepted jump of s from it; ``tol`` (m): Newton step tolerance;
    ``max_iter``: Newton iterations; ``max_step`` (m): Newton step clamp;
    ``global_check`` (m): a warm-started answer farther than this from the centre-line
    is checked against a global search, which wins only if it is more than 1 m nearer
    (so that a vehicle on a turn that overlaps itself stays on its lap).
    """

    window: float = 30.0
    tol: float = 1e-9
    max_iter: int = 25
    max_step: float = 10.0
    global_check: float = 3.0

    @functools.cached_property
    def settings(self) -> np.ndarray:
        """The closest-point part of the kernels' settings array (``kernels.C_*``; the
        preview's entries zero)."""
        C = np.zeros(kn.N_SETTINGS)
        C[[kn.C_TOL, kn.C_MAX_ITER, kn.C_MAX_STEP, kn.C_WINDOW, kn.C_GLOBAL_CHECK]] = (
            self.tol, self.max_iter, self.max_step, self.window, self.global_check)
        return C


class Projection(NamedTuple):
    """Closest point: ``s`` (m), lateral offset ``d`` (m, positive left of the
    centre-line), centre-line pose ``x, y`` (m, world), ``psi`` (rad), ``kappa`` (1/m)."""

    s: float
    d: float
    x: float
    y: float
    psi: float
    kappa: float


def _newton(track: Centreline, px: float, py: float, s: float, p: ProjectionParams):
    """Newton iteration (one compiled call, :func:`.kernels.newton`); returns (s, d, x,
    y, psi, kappa, converged)."""
    return newton(*track.arrays, px, py, s, p.tol, p.max_iter, p.max_step)


def _coarse(track: Centreline, px: float, py: float, centre: float,
            window: float) -> float:
    """Grid arc length nearest to (px, py) within ``window`` of ``centre``."""
    gs, gx, gy = track.grid_s, track.grid_x, track.grid_y
    h = track.grid_spacing
    lo = max(0, int((centre - window) / h))
    hi = min(gs.size, int((centre + window) / h) + 2)
    if hi - lo < 2:  # warm start beyond an end: search the end region
        lo, hi = (0, min(gs.size, 2)) if centre < 0 else (max(0, gs.size - 2), gs.size)
    dist2 = (gx[lo:hi] - px) ** 2 + (gy[lo:hi] - py) ** 2
    return float(gs[lo + int(np.argmin(dist2))])


def _global(track: Centreline, px: float, py: float, p: ProjectionParams):
    """Global search: Newton from the nearest grid point and from the nearest point of
    the first stretch of grid points within one grid spacing of that distance; the
    nearer answer wins, a tie (a turn that overlaps itself) goes to the lower s."""
    gs = track.grid_s
    dist = np.hypot(track.grid_x - px, track.grid_y - py)
    best = int(np.argmin(dist))
    near = np.flatnonzero(dist <= dist[best] + track.grid_spacing)
    run_end = np.flatnonzero(np.diff(near) > 1)
    first = near[: run_end[0] + 1] if run_end.size else near
    first_best = int(first[int(np.argmin(dist[first]))])
    res = _newton(track, px, py, float(gs[first_best]), p)
    if first_best != best:
        other = _newton(track, px, py, float(gs[best]), p)
        if other[6] and (not res[6] or abs(other[1]) < abs(res[1]) - 1e-6):
            res = other
    return res


def project(track: Centreline, px: float, py: float, s_guess: float | None = None,
            params: ProjectionParams = ProjectionParams()) -> Projection:
    """Closest centre-line point to (px, py) (m, world), warm-started from ``s_guess``.

    Beyond the track ends the centre-line extends straight, so s may be < 0 or
    > track.length there.
    """
    if s_guess is None:
        res = _global(track, px, py, params)
    else:
        ok, res = warm_projection(*track.arrays, px, py, s_guess, params.settings)
        if ok:
            s, d, x, y, psi, k, _ = res
            return Projection(s, d, x, y, psi, k)
        if not res[6] or abs(res[0] - s_guess) > params.window:
            res = _newton(track, px, py, _coarse(track, px, py, s_guess, params.window),
                          params)
        if not res[6] or abs(res[1]) > params.global_check:
            g = _global(track, px, py, params)
            if g[6] and (not res[6] or abs(g[1]) < abs(res[1]) - 1.0):
                res = g
    if not res[6]:
        log.debug("closest point: Newton did not converge at (%g, %g)", px, py)
    s, d, x, y, psi, k, _ = res
    return Projection(s, d, x, y, psi, k)
