"""Centre-line geometry against closed forms: arcs, clothoids (Fresnel), point tracks."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import fresnel

from cosim.models.road.geometry import PointsTrack, SegmentTrack


def clothoid_fresnel(u: float, k0: float, c: float, psi0: float = 0.0):
    """Clothoid end point from the Fresnel integrals, independent of the quadrature.

    psi(u) = psi0 + k0 u + c u^2 / 2 = beta + (pi / 2) t^2 with
    t = sqrt(c / pi) (u + k0 / c), beta = psi0 - k0^2 / (2 c); so
    x + i y = e^{i beta} sqrt(pi / c) [C + i S]_{t(0)}^{t(u)}.
    """
    a = math.sqrt(c / math.pi)
    t0, t1 = a * (k0 / c), a * (u + k0 / c)
    S1, C1 = fresnel(t1)
    S0, C0 = fresnel(t0)
    z = complex(math.cos(psi0 - k0**2 / (2 * c)), math.sin(psi0 - k0**2 / (2 * c)))
    z *= math.sqrt(math.pi / c) * complex(C1 - C0, S1 - S0)
    return z.real, z.imag


def test_straight_end_point_and_extension():
    tr = SegmentTrack.from_pieces([(100.0, 0.0, 0.0)], x0=1.0, y0=2.0, psi0=0.3)
    x, y, psi, k = tr.pose(100.0)
    assert x == pytest.approx(1.0 + 100 * math.cos(0.3), abs=1e-12)
    assert y == pytest.approx(2.0 + 100 * math.sin(0.3), abs=1e-12)
    assert (psi, k) == (0.3, 0.0)
    x, y, _, _ = tr.pose(-5.0)  # straight extension behind the start
    assert (x, y) == pytest.approx((1.0 - 5 * math.cos(0.3), 2.0 - 5 * math.sin(0.3)))


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_arc_closed_form(sign):
    R = 50.0
    tr = SegmentTrack.from_pieces([(10.0, 0.0, 0.0), (3 * math.pi * R, sign / R, sign / R)])
    for s in np.linspace(10.0, 10.0 + 3 * math.pi * R, 37):
        th = (s - 10.0) / R
        x, y, psi, k = tr.pose(float(s))
        assert x == pytest.approx(10.0 + R * math.sin(th), abs=1e-9)
        assert y == pytest.approx(sign * R * (1 - math.cos(th)), abs=1e-9)
        assert psi == pytest.approx(sign * th, abs=1e-12)
        assert k == pytest.approx(sign / R)


@pytest.mark.parametrize(
    "length,k0,k1",
    [(60.0, 0.0, 0.02), (40.0, 0.01, 0.05), (25.0, -0.002, 0.2), (300.0, 0.0, 0.001)],
)
def test_clothoid_matches_fresnel_and_curvature_is_linear(length, k0, k1):
    psi0 = 0.4
    tr = SegmentTrack.from_pieces([(length, k0, k1)], psi0=psi0)
    c = (k1 - k0) / length
    for u in np.linspace(0.0, length, 23):
        x, y, psi, k = tr.pose(float(u))
        xf, yf = clothoid_fresnel(float(u), k0, c, psi0)
        assert math.hypot(x - xf, y - yf) < 1e-9
        assert k == pytest.approx(k0 + c * u, abs=1e-14)
        assert psi == pytest.approx(psi0 + k0 * u + 0.5 * c * u * u, abs=1e-12)


def test_decreasing_clothoid_is_mirror_of_increasing():
    """A clothoid from k0 to k1 < k0 traversed forward equals, mirrored in y and in
    curvature sign, the one from -k0 to -k1 (c > 0 case checked against Fresnel)."""
    a = SegmentTrack.from_pieces([(80.0, 0.03, 0.005)])
    b = SegmentTrack.from_pieces([(80.0, -0.03, -0.005)])
    for u in np.linspace(0.0, 80.0, 17):
        xa, ya, pa, ka = a.pose(float(u))
        xb, yb, pb, kb = b.pose(float(u))
        assert (xa, ya, pa, ka) == pytest.approx((xb, -yb, -pb, -kb), abs=1e-12)


def test_chain_is_g1_continuous():
    pieces = [(50.0, 0.0, 0.0), (20.0, 0.0, 0.02), (100.0, 0.02, 0.02), (20.0, 0.02, -0.01),
              (30.0, -0.01, -0.01)]
    tr = SegmentTrack.from_pieces(pieces)
    s_j = np.cumsum([p[0] for p in pieces])[:-1]
    for s in s_j:
        a = tr.pose(float(s) - 1e-9)
        b = tr.pose(float(s) + 1e-9)
        assert a[:3] == pytest.approx(b[:3], abs=1e-8)
    assert tr.length == pytest.approx(220.0)


def test_closed_points_track_of_a_circle():
    R = 50.0
    th = np.linspace(0.0, 2 * math.pi, 158, endpoint=False)
    tr = PointsTrack(R * np.sin(th), R * (1 - np.cos(th)), closed=True)
    assert tr.length == pytest.approx(2 * math.pi * R, rel=1e-5)
    for s in np.linspace(1.0, tr.length - 1.0, 29):
        x, y, psi, k = tr.pose(float(s))
        assert math.hypot(x, y - R) == pytest.approx(R, abs=2e-4)
        assert k == pytest.approx(1.0 / R, rel=2e-3)
        assert psi == pytest.approx(s / R, abs=2e-4)


def test_points_track_rejects_too_few_points():
    with pytest.raises(ValueError, match="at least 3"):
        PointsTrack([0.0, 1.0], [0.0, 0.0])


def test_points_track_closest_point_is_radial_and_ends_extend_straight():
    """On a points track of a half circle (R = 50 m, centre (0, R), turning left) the
    closest point to a point at radius r and angle theta is at s = R theta, offset
    R - r (positive left, towards the centre); beyond its ends the centre-line goes on
    along the end tangents."""
    from cosim.models.road.projection import project

    R = 50.0
    th = np.linspace(0.0, math.pi, 80)
    tr = PointsTrack(R * np.sin(th), R * (1 - np.cos(th)))
    for theta, r in ((0.4, 47.0), (1.3, 52.5), (2.6, 49.0)):
        px, py = r * math.sin(theta), R - r * math.cos(theta)
        pr = project(tr, px, py, R * theta + 1.5)
        assert pr.s == pytest.approx(R * theta, abs=5e-3)
        assert pr.d == pytest.approx(R - r, abs=2e-4)
    x0, y0, psi0, _ = tr.pose(0.0)
    assert tr.pose(-3.0)[:3] == pytest.approx((x0 - 3.0 * math.cos(psi0),
                                              y0 - 3.0 * math.sin(psi0), psi0), abs=1e-12)
    x1, y1, psi1, _ = tr.pose(tr.length)
    assert tr.pose(tr.length + 2.0) == pytest.approx(
        (x1 + 2.0 * math.cos(psi1), y1 + 2.0 * math.sin(psi1), psi1, 0.0), abs=1e-12)
