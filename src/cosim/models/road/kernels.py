"""The centre-line's compiled per-step laws: pose at an arc length, closest point.

A centre-line (:mod:`.geometry`) hands its tables to the kernels as
:class:`TrackArrays`:

* a segment track (``kind`` ``SEGMENTS``): ``table`` one row per segment (``S_*``
  columns: start arc length, length (m), start pose x, y (m, world), psi (rad),
  start curvature k0 (1/m), curvature rate dk (1/m^2), the segment kind (``STRAIGHT``,
  ``ARC``, ``CLOTHOID``), the first row of its quadrature knots and their number);
  ``knots`` the clothoids' knots (rows: local arc length u (m), x, y (m, world));
  ``end``: track length (m), end pose x, y, psi and cos, sin of psi;
* a points track (``POINTS``): ``table`` one row per sample (``P_*`` columns: arc
  length s, x, y (m, world), cos psi, sin psi, psi (rad), curvature (1/m)); ``knots``
  empty; ``end``: the track length (m).

The laws are the plain-float Python ones they replaced, operation for operation
(``tests/unit/test_road_geometry.py`` checks them against closed forms and the
Fresnel integrals).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from cosim.models.mbs.jit import njit

__all__ = ["TrackArrays", "newton", "track_pose"]

SEGMENTS, POINTS = 0, 1  #: TrackArrays.kind
STRAIGHT, ARC, CLOTHOID = 0, 1, 2  #: segment kinds (column S_KIND)
(S_START, S_LENGTH, S_X0, S_Y0, S_PSI0, S_K0, S_DK, S_KIND, S_KNOT, S_N_KNOTS) = range(10)
P_S, P_X, P_Y, P_C, P_SN, P_PSI, P_K = range(7)
E_LENGTH, E_X, E_Y, E_PSI, E_C, E_SN = range(6)

# Gauss-Legendre 4-point nodes and weights on [0, 1].
GL_X = np.array([0.5 * (1.0 + float(x)) for x in np.polynomial.legendre.leggauss(4)[0]])
GL_W = np.array([0.5 * float(w) for w in np.polynomial.legendre.leggauss(4)[1]])
KNOT_SPACING = 1.0  #: m, clothoid quadrature knots


class TrackArrays(NamedTuple):
    """A centre-line's tables for the kernels (see the module doc)."""

    kind: int
    table: np.ndarray
    knots: np.ndarray
    end: np.ndarray


@njit
def _bisect_right(a: np.ndarray, x: float) -> int:
    """``bisect.bisect_right`` on the sorted column ``a``."""
    lo, hi = 0, a.shape[0]
    while lo < hi:
        mid = (lo + hi) // 2
        if x < a[mid]:
            hi = mid
        else:
            lo = mid + 1
    return lo


@njit
def _segment_pose(row: np.ndarray, knots: np.ndarray,
                  u: float) -> tuple[float, float, float, float]:
    """(x, y, psi, kappa) of one segment at local arc length ``u`` (m, may lie outside
    it); a clothoid integrates from its nearest knot."""
    psi0, k0 = row[S_PSI0], row[S_K0]
    kind = row[S_KIND]
    if kind == STRAIGHT:
        c, s = math.cos(psi0), math.sin(psi0)
        return row[S_X0] + u * c, row[S_Y0] + u * s, psi0, 0.0
    if kind == ARC:
        psi = psi0 + k0 * u
        x = row[S_X0] + (math.sin(psi) - math.sin(psi0)) / k0
        y = row[S_Y0] - (math.cos(psi) - math.cos(psi0)) / k0
        return x, y, psi, k0
    i = int(u / KNOT_SPACING + 0.5)
    n = int(row[S_N_KNOTS]) - 1
    i = 0 if i < 0 else (n if i > n else i)
    knot = knots[int(row[S_KNOT]) + i]
    ua = knot[0]
    h = u - ua
    dk = row[S_DK]
    sx = sy = 0.0
    for j in range(GL_X.shape[0]):
        w = ua + h * GL_X[j]
        p = psi0 + k0 * w + 0.5 * dk * w * w
        sx += GL_W[j] * math.cos(p)
        sy += GL_W[j] * math.sin(p)
    psi = psi0 + k0 * u + 0.5 * dk * u * u
    return knot[1] + h * sx, knot[2] + h * sy, psi, k0 + dk * u


@njit
def _segments_pose(table: np.ndarray, knots: np.ndarray, end: np.ndarray,
                   s: float) -> tuple[float, float, float, float]:
    """Pose on a segment track, continued straight beyond its ends."""
    if s <= 0.0:
        first = table[0]
        if s < 0.0:
            psi0 = first[S_PSI0]
            c, sn = math.cos(psi0), math.sin(psi0)
            return first[S_X0] + s * c, first[S_Y0] + s * sn, psi0, 0.0
        return _segment_pose(first, knots, 0.0)
    length = end[E_LENGTH]
    if s > length:
        u = s - length
        return end[E_X] + u * end[E_C], end[E_Y] + u * end[E_SN], end[E_PSI], 0.0
    i = _bisect_right(table[:, S_START], s) - 1
    return _segment_pose(table[i], knots, s - table[i, S_START])


@njit
def _points_pose(table: np.ndarray, end: np.ndarray,
                 s: float) -> tuple[float, float, float, float]:
    """Pose on a points track: a cubic Hermite curve on the samples' positions and
    unit tangents, heading and curvature linear; straight beyond the ends."""
    if s <= 0.0 or s >= end[E_LENGTH]:
        r = table[0] if s <= 0.0 else table[table.shape[0] - 1]
        u = s - r[P_S]
        return (r[P_X] + u * r[P_C], r[P_Y] + u * r[P_SN], r[P_PSI],
                r[P_K] if u == 0.0 else 0.0)
    i = _bisect_right(table[:, P_S], s) - 1
    a, b = table[i], table[i + 1]
    h = b[P_S] - a[P_S]
    t = (s - a[P_S]) / h
    t2, t3 = t * t, t * t * t
    h00, h10 = 2.0 * t3 - 3.0 * t2 + 1.0, t3 - 2.0 * t2 + t
    h01, h11 = -2.0 * t3 + 3.0 * t2, t3 - t2
    x = h00 * a[P_X] + h10 * h * a[P_C] + h01 * b[P_X] + h11 * h * b[P_C]
    y = h00 * a[P_Y] + h10 * h * a[P_SN] + h01 * b[P_Y] + h11 * h * b[P_SN]
    psi = a[P_PSI] + t * (b[P_PSI] - a[P_PSI])
    k = a[P_K] + t * (b[P_K] - a[P_K])
    return x, y, psi, k


@njit
def track_pose(kind: int, table: np.ndarray, knots: np.ndarray, end: np.ndarray,
               s: float) -> tuple[float, float, float, float]:
    """(x, y (m, world), psi (rad), kappa (1/m)) at arc length ``s`` (m)."""
    if kind == POINTS:
        return _points_pose(table, end, s)
    return _segments_pose(table, knots, end, s)


@njit
def newton(kind: int, table: np.ndarray, knots: np.ndarray, end: np.ndarray, px: float,
           py: float, s: float, tol: float, max_iter: int,
           max_step: float) -> tuple[float, float, float, float, float, float, bool]:
    """Newton's method for the closest centre-line point to (px, py) (m, world) from
    ``s`` (m): (s, d, x, y, psi, kappa, converged) with d the signed lateral offset
    (m, positive left) and the centre-line pose at s; steps clamped to ``max_step``
    (m), stopped below ``tol`` (m); converged: the last step below 1e-6 m."""
    step = math.inf
    x = y = psi = k = d = 0.0
    for _ in range(max_iter):
        x, y, psi, k = track_pose(kind, table, knots, end, s)
        c, sn = math.cos(psi), math.sin(psi)
        ex, ey = px - x, py - y
        f = ex * c + ey * sn
        d = ey * c - ex * sn
        den = 1.0 - k * d
        if den < 0.05:  # beyond the centre of curvature: take a gradient-like step
            den = 0.05
        step = f / den
        if step > max_step:
            step = max_step
        elif step < -max_step:
            step = -max_step
        s += step
        if abs(step) < tol:
            break
    return s, d, x, y, psi, k, abs(step) < 1e-6


#: the settings array of :func:`warm_projection` and the preview kernels: the closest
#: point's Newton tolerance (m), iterations, step clamp (m), warm-start window (m) and
#: global-check distance (m) (``projection.ProjectionParams``); the preview's fixed
#: look-ahead s0 (m), preview time (s) and lateral mode (0 predicted, 1 sensor)
(C_TOL, C_MAX_ITER, C_MAX_STEP, C_WINDOW, C_GLOBAL_CHECK, C_S0, C_T_PREVIEW,
 C_SENSOR_MODE) = range(8)
N_SETTINGS = 8
_TWO_PI = 2.0 * math.pi


@njit
def wrap_angle(a: float) -> float:
    """Angle wrapped to (-pi, pi] (rad). (``np.fmod``: numba has no ``math.fmod``; both
    are the exact C ``fmod``.)"""
    a = np.fmod(a + math.pi, _TWO_PI)
    if a <= 0.0:
        a += _TWO_PI
    return a - math.pi


@njit
def warm_projection(kind: int, table: np.ndarray, knots: np.ndarray, end: np.ndarray,
                    px: float, py: float, s_guess: float, C: np.ndarray):
    """:func:`newton` from the warm start ``s_guess`` (m) and whether its answer stands:
    converged, within the window of the warm start and within the global-check
    distance of the centre-line (else the caller searches further); returns
    (accepted, (s, d, x, y, psi, kappa, converged))."""
    res = newton(kind, table, knots, end, px, py, s_guess, C[C_TOL], int(C[C_MAX_ITER]),
                 C[C_MAX_STEP])
    near = not abs(res[0] - s_guess) > C[C_WINDOW]
    on_line = not abs(res[1]) > C[C_GLOBAL_CHECK]
    return res[6] and near and on_line, res


@njit
def preview_at(kind: int, table: np.ndarray, knots: np.ndarray, end: np.ndarray, x: float,
               y: float, heading: float, speed: float, s: float, d: float, psi: float,
               kappa: float, C: np.ndarray, out: np.ndarray) -> None:
    """The preview reading (``preview.PreviewReading`` order: s, lateral offset, ds/dt,
    s_preview, lateral error, heading error, curvature, track heading) into ``out``
    for the vehicle point (x, y) (m, world), ``heading`` (rad), ``speed`` (m/s) and its
    closest centre-line point (s, d (m), psi (rad), kappa (1/m)) (paper eq. 5)."""
    dpsi = heading - psi
    den = 1.0 - kappa * d
    s_dot = speed * math.cos(dpsi) / (den if den > 0.05 else 0.05)
    L = C[C_S0] + C[C_T_PREVIEW] * s_dot
    sp = s + L
    xp, yp, psip, kp = track_pose(kind, table, knots, end, sp)
    if C[C_SENSOR_MODE] == 0.0:
        e_lat = -(d + L * math.sin(dpsi))
    else:
        ch, sh = math.cos(heading), math.sin(heading)
        e_lat = (yp - (y + L * sh)) * ch - (xp - (x + L * ch)) * sh
    out[0], out[1], out[2], out[3] = s, d, s_dot, sp
    out[4], out[5], out[6], out[7] = e_lat, wrap_angle(psip - heading), kp, psi


@njit
def warm_preview(kind: int, table: np.ndarray, knots: np.ndarray, end: np.ndarray, x: float,
                 y: float, heading: float, speed: float, s_guess: float, C: np.ndarray,
                 out: np.ndarray) -> bool:
    """:func:`preview_at` at the closest point found from the warm start ``s_guess``
    (m), if it stands (:func:`warm_projection`); False (``out`` untouched) if not."""
    ok, res = warm_projection(kind, table, knots, end, x, y, s_guess, C)
    if not ok:
        return False
    preview_at(kind, table, knots, end, x, y, heading, speed, res[0], res[1], res[4], res[5],
               C, out)
    return True
