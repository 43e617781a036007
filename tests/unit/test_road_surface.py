"""Road surfaces: ISO 8608 PSD level and slope (Welch), seeding, bumps, ramps, normals."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.signal import welch

from cosim.models.road.surface import (
    ISO8608_GD_N0,
    ISO8608_N0,
    Feature,
    RoadSurface,
    RoughnessParams,
    iso8608_profile,
    jump_geometry,
)

# ISO 8608 class limits of Gd(n0), m^3 (shared/reference/iso2631_iso8608.md)
CLASS_LIMITS = {c: (g / 2.0, g * 2.0) for c, g in ISO8608_GD_N0.items()}


def fit_psd(road_class: str, seed: int = 7) -> tuple[float, float]:
    """Welch PSD of a 3.3 km profile, least-squares line in log-log over 0.05-2 c/m:
    returns (Gd(n0) m^3, exponent)."""
    dx, h = iso8608_profile(RoughnessParams(road_class, seed=seed), 3000.0)
    n, G = welch(h, fs=1.0 / dx, nperseg=8192, detrend="constant")
    band = (n >= 0.05) & (n <= 2.0)
    slope, icpt = np.polyfit(np.log10(n[band] / ISO8608_N0), np.log10(G[band]), 1)
    return 10.0**icpt, slope


@pytest.mark.parametrize("road_class", list("ABCDEFGH"))
def test_iso8608_psd_follows_class_level_and_slope(road_class):
    gd, w = fit_psd(road_class)
    lo, hi = CLASS_LIMITS[road_class]
    assert lo < gd < hi
    assert gd == pytest.approx(ISO8608_GD_N0[road_class], rel=0.10)
    assert w == pytest.approx(-2.0, abs=0.05)


def test_iso8608_rms_matches_the_band_integral():
    """Variance = int Gd dn = Gd(n0) n0^2 (1/n_lo - 1/n_hi) over the band."""
    p = RoughnessParams("D", seed=3)
    _, h = iso8608_profile(p, 5000.0)
    lo, hi = p.band
    var = p.level * ISO8608_N0**2 * (1 / lo - 1 / hi)
    assert np.std(h) == pytest.approx(math.sqrt(var), rel=0.02)


def test_seeded_profiles_repeat_and_differ():
    a = iso8608_profile(RoughnessParams("C", seed=1), 500.0)[1]
    b = iso8608_profile(RoughnessParams("C", seed=1), 500.0)[1]
    c = iso8608_profile(RoughnessParams("C", seed=2), 500.0)[1]
    assert np.array_equal(a, b)
    assert np.corrcoef(a, c)[0, 1] < 0.2


def test_surface_interpolates_grid_fades_in_and_has_consistent_slope():
    p = RoughnessParams("E", seed=5, fade_in=10.0)
    surf = RoadSurface(300.0, p)
    dx, h = iso8608_profile(p, 500.0)
    assert surf.height_slope(0.0) == (0.0, 0.0)
    assert surf.height_slope(-3.0) == (0.0, 0.0)
    s = 1234.0 * dx  # a grid point beyond the fade-in
    assert surf.height_slope(s)[0] == pytest.approx(h[1234], abs=1e-15)
    for s in (4.013, 57.311, 211.707):  # slope = derivative of height (central difference)
        e = 1e-6
        num = (surf.height_slope(s + e)[0] - surf.height_slope(s - e)[0]) / (2 * e)
        assert surf.height_slope(s)[1] == pytest.approx(num, rel=1e-4, abs=1e-8)


def test_bump_and_ramp_heights_and_normal():
    surf = RoadSurface(100.0, None, (Feature("bump", 10.0, 0.5, 0.03),
                                     Feature("ramp", 50.0, 2.0, 0.1)))
    assert surf.height_slope(9.0) == (0.0, 0.0)
    assert surf.height_slope(10.25)[0] == pytest.approx(0.03)  # crest
    assert surf.height_slope(10.125)[1] == pytest.approx(math.pi * 0.03 / 0.5)  # max slope
    assert surf.height_slope(20.0) == (0.0, 0.0)
    assert surf.height_slope(51.0) == pytest.approx((0.05, 0.05))
    assert surf.height_slope(80.0) == pytest.approx((0.1, 0.0))
    # normal on the ramp, track heading 90 deg (along +y): tilted towards -y
    z, nx, ny, nz = surf.height_normal(51.0, math.pi / 2)
    assert z == pytest.approx(0.05)
    assert (nx, ny, nz) == pytest.approx((0.0, -0.05 / math.sqrt(1.0025),
                                          1 / math.sqrt(1.0025)))
    assert RoadSurface(100.0).height_normal(3.0, 0.2) == (0.0, 0.0, 0.0, 1.0)


def test_roughness_params_validate():
    with pytest.raises(ValueError, match="ISO 8608 class must be one of A-H"):
        RoughnessParams("J")
    with pytest.raises(ValueError, match="above the grid's Nyquist"):
        RoughnessParams("A", dx=0.5)


def _takeoff(height=0.8, length=7.0, angle_deg=10.0, s=20.0):
    return Feature("takeoff", s, length, height, math.radians(angle_deg))


def test_takeoff_ramp_closed_form_geometry():
    """Arc of radius rho = (L tan(theta) - H) cos(theta) / (1 - cos(theta)) tangent to
    the level road, then the lip straight: heights, slopes and curvature of the closed
    form; continuous in height and slope at the arc's end, level at H after the lip."""
    f = _takeoff()
    g = f.jump
    th = math.radians(10.0)
    rho = (7.0 * math.tan(th) - 0.8) * math.cos(th) / (1.0 - math.cos(th))
    assert g.radius == pytest.approx(rho, rel=1e-14)
    assert g.radius == pytest.approx(28.15193, abs=1e-5)
    surf = RoadSurface(100.0, None, (f,))
    assert surf.height_slope(20.0) == (0.0, 0.0)
    u1 = rho * math.sin(th)
    for u in (0.5, 2.0, 0.999 * u1):  # on the arc: circle of radius rho centred above
        h, dh = surf.height_slope(20.0 + u)
        assert (u**2 + (rho - h) ** 2) == pytest.approx(rho**2, rel=1e-13)
        assert dh == pytest.approx(u / math.sqrt(rho**2 - u**2), rel=1e-13)
        e = 1e-4  # curvature h'' / (1 + h'^2)^1.5 = 1 / rho
        hp, hm = surf.height_slope(20.0 + u + e)[0], surf.height_slope(20.0 + u - e)[0]
        d2 = (hp - 2 * h + hm) / e**2
        assert d2 / (1 + dh * dh) ** 1.5 == pytest.approx(1.0 / rho, rel=1e-4)
    h_a, s_a = surf.height_slope(20.0 + u1 - 1e-9)
    h_b, s_b = surf.height_slope(20.0 + u1 + 1e-9)
    assert h_a == pytest.approx(h_b, abs=1e-9) and s_a == pytest.approx(s_b, abs=1e-7)
    assert s_b == pytest.approx(math.tan(th), rel=1e-12)  # the lip straight
    h_lip, s_lip = surf.height_slope(27.0 - 1e-12)
    assert h_lip == pytest.approx(0.8, abs=1e-11)
    assert s_lip == pytest.approx(math.tan(th))
    assert surf.height_slope(30.0) == (0.8, 0.0)  # the deck
    # the normal on the lip straight is tilted back by theta
    _, nx, ny, nz = surf.height_normal(26.0, 0.0)
    assert (nx, ny, nz) == pytest.approx((-math.sin(th), 0.0, math.cos(th)), abs=1e-14)


def test_landing_ramp_is_the_takeoff_mirrored():
    """A landing ramp dropping H over L from a deck, leaving at angle beta: h(s_b - u) =
    H_takeoff(u) - H, slope mirrored; a table top (take-off, deck, landing of a larger
    drop) ends below the start by the difference."""
    land = Feature("landing", 40.0, 8.0, 1.5, math.radians(14.0))
    ref = RoadSurface(100.0, None, (Feature("takeoff", 0.0, 8.0, 1.5, math.radians(14.0)),))
    surf = RoadSurface(100.0, None, (land,))
    for u in (0.0, 0.3, 2.0, 5.0, 7.9, 8.0, 9.0):
        h, dh = surf.height_slope(48.0 - u)
        hr, dhr = ref.height_slope(u)
        assert h == pytest.approx(hr - 1.5, abs=1e-14)
        assert dh == pytest.approx(-dhr, abs=1e-14)
    assert surf.height_slope(40.0 + 1e-9)[1] == pytest.approx(-math.tan(math.radians(14.0)))
    table = RoadSurface(100.0, None, (_takeoff(s=10.0), land))
    assert table.height_slope(35.0) == (0.8, 0.0)
    assert table.height_slope(60.0)[0] == pytest.approx(0.8 - 1.5, abs=1e-15)


def test_jump_ramp_limits():
    """H between L tan(theta/2) (a single arc) and L tan(theta) (a straight wedge)."""
    arc = jump_geometry(7.0 * math.tan(math.radians(5.0)), 7.0, math.radians(10.0))
    assert arc.arc_length == pytest.approx(7.0)  # all arc
    wedge = jump_geometry(7.0 * math.tan(math.radians(10.0)), 7.0, math.radians(10.0))
    assert wedge.radius == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(ValueError, match=r"height must be between 0.6124 m \(a circular "
                                         r"arc\) and 1.234 m \(a straight wedge\), got 2 m"):
        Feature("takeoff", 0.0, 7.0, 2.0, math.radians(10.0))
    with pytest.raises(ValueError, match="jump ramp angle must be between 0 and 90 deg"):
        Feature("landing", 0.0, 7.0, 0.5, 0.0)
    with pytest.raises(ValueError, match="surface feature type must be one of bump, ramp, "
                                         "takeoff, landing; got 'kicker'"):
        Feature("kicker", 0.0, 7.0, 0.5)
