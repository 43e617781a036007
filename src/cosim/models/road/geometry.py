"""Track centre-lines: piecewise linear-curvature curves and sampled point curves.

Frame: world ISO 8855 (x forward at start, y left, z up); the centre-line lies in the
world x-y plane. Arc length ``s`` in m, heading ``psi`` in rad about world z (0 along
+x, positive turning left), curvature ``kappa`` in 1/m (positive turning left).

Straights, arcs and clothoids are one kind of segment: curvature linear in arc length,
``kappa(u) = k0 + dk u`` on ``0 <= u <= length``. Heading is then exact,
``psi(u) = psi0 + k0 u + dk u^2 / 2``; positions are closed form for straights and arcs
and, for clothoids, a 4-point Gauss-Legendre quadrature of (cos psi, sin psi) from the
nearest of knots 1 m apart (the knots integrated the same way at construction). The
quadrature error over half a metre is below 1e-12 m for any road curvature; the tests
check it against the Fresnel integrals (``scipy.special.fresnel``).

Beyond either end the centre-line continues as a straight along the end tangent, so
that a preview point past the end of the track is still defined.

Both kinds evaluate their pose with the compiled kernels of :mod:`.kernels` on tables
built here (``Centreline.arrays``), so that the closest-point search runs in one
compiled call.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from cosim.models.road import kernels as kn

__all__ = ["Segment", "SegmentTrack", "PointsTrack", "Centreline"]

_KINDS = {"straight": kn.STRAIGHT, "arc": kn.ARC, "clothoid": kn.CLOTHOID}
_EPS_K = 1e-12  # 1/m, curvature treated as zero
_EPS_DK = 1e-15  # 1/m^2, curvature rate treated as zero


@dataclass(frozen=True)
class Segment:
    """One linear-curvature piece of a centre-line.

    ``s_start`` (m) is its arc length at the start on the whole track; ``x0, y0`` (m,
    world), ``psi0`` (rad) the start pose; ``k0`` (1/m) the start curvature and ``dk``
    (1/m^2) the curvature rate; ``length`` (m) > 0.
    """

    s_start: float
    length: float
    x0: float
    y0: float
    psi0: float
    k0: float
    dk: float

    @property
    def kind(self) -> str:
        """'straight', 'arc' or 'clothoid'."""
        if abs(self.dk) > _EPS_DK:
            return "clothoid"
        return "arc" if abs(self.k0) > _EPS_K else "straight"


def _clothoid_knots(seg: Segment) -> np.ndarray:
    """Quadrature knots of a clothoid every ``kernels.KNOT_SPACING`` m (and at its end):
    rows (u, x, y) (m), positions by 4-point Gauss-Legendre quadrature per interval."""
    n = max(1, math.ceil(seg.length / kn.KNOT_SPACING))
    u = np.arange(n + 1) * kn.KNOT_SPACING
    u[-1] = seg.length
    a, b = u[:-1], u[1:]
    h = b - a
    w = a[:, None] + h[:, None] * kn.GL_X[None, :]
    psi = seg.psi0 + seg.k0 * w + 0.5 * seg.dk * w * w
    dx = (np.cos(psi) * kn.GL_W).sum(axis=1) * h
    dy = (np.sin(psi) * kn.GL_W).sum(axis=1) * h
    x = seg.x0 + np.concatenate(([0.0], np.cumsum(dx)))
    y = seg.y0 + np.concatenate(([0.0], np.cumsum(dy)))
    return np.column_stack([u, x, y])


def _segment_end(seg: Segment) -> tuple[float, float, float, float]:
    """(x, y (m, world), psi (rad), kappa (1/m)) at the end of one segment."""
    table, knots = _segment_tables((seg,))
    return kn._segment_pose(table[0], knots, seg.length)


def _segment_tables(segments: Sequence[Segment]) -> tuple[np.ndarray, np.ndarray]:
    """(table, knots) of :class:`kernels.TrackArrays` for a segment track."""
    rows, knots, first = [], [], 0
    for seg in segments:
        kind = _KINDS[seg.kind]
        k = _clothoid_knots(seg) if kind == kn.CLOTHOID else np.zeros((0, 3))
        rows.append((seg.s_start, seg.length, seg.x0, seg.y0, seg.psi0, seg.k0, seg.dk,
                     kind, first, len(k)))
        knots.append(k)
        first += len(k)
    return np.array(rows, dtype=float), np.ascontiguousarray(np.concatenate(knots))


class Centreline:
    """Interface of a track centre-line (see :class:`SegmentTrack`, :class:`PointsTrack`).

    ``length`` (m); ``pose(s)`` -> (x, y, psi, kappa) as plain floats at arc length s
    (straight extension beyond the ends); ``grid_s, grid_x, grid_y`` numpy arrays of
    points at most ``grid_spacing`` (m) apart for the coarse closest-point search.
    """

    length: float
    grid_spacing: float
    grid_s: np.ndarray
    grid_x: np.ndarray
    #: the tables of the compiled pose and closest-point kernels
    arrays: kn.TrackArrays
    grid_y: np.ndarray

    def pose(self, s: float) -> tuple[float, float, float, float]:
        """(x, y (m, world), psi (rad), kappa (1/m)) at arc length ``s`` (m)."""
        return kn.track_pose(*self.arrays, s)

    def _build_grid(self, spacing: float) -> None:
        n = max(2, math.ceil(self.length / spacing) + 1)
        s = np.linspace(0.0, self.length, n)
        xy = np.array([self.pose(float(si))[:2] for si in s])
        self.grid_spacing = float(self.length / (n - 1))
        self.grid_s, self.grid_x, self.grid_y = s, xy[:, 0].copy(), xy[:, 1].copy()


class SegmentTrack(Centreline):
    """A centre-line made of straight, arc and clothoid :class:`Segment` pieces."""

    def __init__(self, segments: Sequence[Segment], grid_spacing: float = 1.0):
        if not segments:
            raise ValueError("a track needs at least one segment")
        self.segments = tuple(segments)
        last = self.segments[-1]
        self.length = last.s_start + last.length
        table, knots = _segment_tables(self.segments)
        x1, y1, psi1, _ = kn._segment_pose(table[-1], knots, last.length)
        end = np.array([self.length, x1, y1, psi1, math.cos(psi1), math.sin(psi1)])
        self.arrays = kn.TrackArrays(kn.SEGMENTS, table, knots, end)
        self._build_grid(grid_spacing)

    @classmethod
    def from_pieces(
        cls,
        pieces: Sequence[tuple[float, float, float]],
        x0: float = 0.0,
        y0: float = 0.0,
        psi0: float = 0.0,
        grid_spacing: float = 1.0,
    ) -> SegmentTrack:
        """Chain pieces ``(length m, k_start 1/m, k_end 1/m)`` tangentially from a start pose."""
        segs: list[Segment] = []
        s, x, y, psi = 0.0, x0, y0, psi0
        for length, k_a, k_b in pieces:
            if not length > 0.0:
                raise ValueError(f"segment {len(segs)}: length must be > 0, got {length}")
            seg = Segment(s, float(length), x, y, psi, float(k_a), (k_b - k_a) / length)
            segs.append(seg)
            x, y, psi, _ = _segment_end(seg)
            s += seg.length
        return cls(segs, grid_spacing)


class PointsTrack(Centreline):
    """A centre-line through measured points (e.g. from a CSV of x, y in m, world).

    A cubic spline in chord length through the points is resampled every
    ``spacing`` m (two passes, so that the parameter is arc length to well below a
    millimetre per metre); between samples the position is a cubic Hermite curve on the
    sampled positions and unit tangents, heading and curvature are linear. Set
    ``closed`` when the last point joins the first (periodic spline).
    """

    def __init__(self, x: Sequence[float], y: Sequence[float], spacing: float = 0.5,
                 closed: bool = False):
        from scipy.interpolate import CubicSpline

        px = np.asarray(x, dtype=float)
        py = np.asarray(y, dtype=float)
        if px.shape != py.shape or px.ndim != 1 or px.size < 3:
            raise ValueError("a points track needs at least 3 (x, y) points")
        if closed and (px[0] != px[-1] or py[0] != py[-1]):
            px, py = np.append(px, px[0]), np.append(py, py[0])
        bc = "periodic" if closed else "not-a-knot"
        for _ in range(2):
            t = np.concatenate(([0.0], np.cumsum(np.hypot(np.diff(px), np.diff(py)))))
            if np.any(np.diff(t) <= 0.0):
                raise ValueError("a points track must not repeat consecutive points")
            sx, sy = CubicSpline(t, px, bc_type=bc), CubicSpline(t, py, bc_type=bc)
            n = max(3, math.ceil(t[-1] / spacing) + 1)
            tt = np.linspace(0.0, t[-1], n)
            px, py = sx(tt), sy(tt)
        s = np.concatenate(([0.0], np.cumsum(np.hypot(np.diff(px), np.diff(py)))))
        dx, dy = sx(tt, 1), sy(tt, 1)
        ddx, ddy = sx(tt, 2), sy(tt, 2)
        speed = np.hypot(dx, dy)
        psi = np.unwrap(np.arctan2(dy, dx))
        kappa = (dx * ddy - dy * ddx) / speed**3
        self.length = float(s[-1])
        table = np.column_stack([s, px, py, np.cos(psi), np.sin(psi), psi, kappa])
        self.arrays = kn.TrackArrays(kn.POINTS, np.ascontiguousarray(table), np.zeros((0, 3)),
                                     np.array([self.length]))
        self._build_grid(spacing)
