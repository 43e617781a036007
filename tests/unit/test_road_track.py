"""Track YAML/CSV loading, the shipped tracks, speed profiles, error reporting."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from cosim.models.road.geometry import PointsTrack
from cosim.models.road.track import SpeedProfile, load_road

TRACKS = Path(__file__).resolve().parents[2] / "configs" / "tracks"


def test_circuit_track_geometry():
    road = load_road(TRACKS / "circuit.yaml")
    c = road.centreline
    # straight 100 m, clothoid 15 m to 1/50, then three laps of R = 50 m
    assert c.length == pytest.approx(115.0 + 3 * 2 * math.pi * 50.0)
    assert c.pose(50.0) == pytest.approx((50.0, 0.0, 0.0, 0.0))
    assert c.pose(107.5)[3] == pytest.approx(0.01)  # mid-clothoid curvature
    # on the arc: constant distance 50 m from the turn centre
    x0, y0, psi0, _ = c.pose(115.0)
    cx, cy = x0 - 50.0 * math.sin(psi0), y0 + 50.0 * math.cos(psi0)
    for s in np.linspace(115.0, c.length, 50):
        x, y, _, k = c.pose(float(s))
        assert math.hypot(x - cx, y - cy) == pytest.approx(50.0, abs=1e-9)
        assert k == pytest.approx(0.02)
    assert road.speed(300.0) == 15.0
    assert road.surface.is_flat


def test_crossover_reaches_the_lane_offset():
    c = load_road(TRACKS / "crossover.yaml").centreline
    x, y, psi, k = c.pose(130.0)  # end of the four clothoids
    assert y == pytest.approx(3.5, abs=1e-3)
    assert (psi, k) == pytest.approx((0.0, 0.0), abs=1e-12)
    assert max(c.pose(float(s))[2] for s in np.linspace(80, 130, 101)) == pytest.approx(
        0.011224 * 12.5, rel=1e-3)


@pytest.mark.parametrize("name", ["straight", "circuit_r100", "bad_road"])
def test_other_tracks_load(name):
    road = load_road(TRACKS / f"{name}.yaml")
    assert road.centreline.length > 500.0


def test_bad_road_surface_from_yaml_and_override():
    road = load_road(TRACKS / "bad_road.yaml")
    assert not road.surface.is_flat
    assert road.surface.height_slope(300.25)[0] != 0.0
    flat = load_road(TRACKS / "bad_road.yaml", surface_class="flat")
    assert flat.surface.height_slope(100.0)[0] == 0.0  # features remain, roughness gone
    assert flat.surface.height_slope(300.25)[0] == pytest.approx(0.03)


def test_inline_yaml_and_speed_profile():
    road = load_road("segments: [{type: straight, length: 50}, "
                     "{type: arc, radius: 20, length: 10, direction: right}]\n"
                     "speed: [[0, 5], [40, 15]]\n")
    assert road.centreline.pose(55.0)[3] == pytest.approx(-0.05)
    assert road.speed(20.0) == pytest.approx(10.0)
    assert road.speed(-1.0) == 5.0 and road.speed(99.0) == 15.0


def test_csv_points_track(tmp_path):
    th = np.linspace(0.0, math.pi, 60)
    rows = "\n".join(f"{30 * math.sin(t):.9f},{30 * (1 - math.cos(t)):.9f}" for t in th)
    (tmp_path / "half.csv").write_text("x,y\n" + rows + "\n")
    road = load_road(tmp_path / "half.csv")
    assert isinstance(road.centreline, PointsTrack)
    assert road.centreline.length == pytest.approx(math.pi * 30.0, rel=1e-4)
    (tmp_path / "t.yaml").write_text("points: {file: half.csv}\nspeed: 8\n")
    assert load_road(tmp_path / "t.yaml").speed(0.0) == 8.0


def test_all_problems_reported_together():
    with pytest.raises(ValueError) as exc:
        load_road({"segments": [{"type": "loop", "length": 3},
                                {"type": "arc", "length": 10},
                                {"type": "straight", "length": -1}],
                   "speed": "fast", "colour": "red"})
    msg = str(exc.value)
    for part in ("unknown track key 'colour'",
                 "segment 0: type must be straight, arc or clothoid, got 'loop'",
                 "segment 1: an arc needs 'radius' > 0 m or 'curvature'",
                 "segment 2: needs a 'length' > 0 m",
                 "speed: a number or a list of [s, v] pairs"):
        assert part in msg


def test_speed_profile_validates():
    with pytest.raises(ValueError, match="s values must increase"):
        SpeedProfile((0.0, 0.0), (1.0, 2.0))


def test_jump_features_from_yaml():
    """A table top in track YAML: angles in degrees; problems named per feature."""
    road = load_road("segments: [{type: straight, length: 100}]\nspeed: 12\n"
                     "surface: {features: [{type: takeoff, s: 20, length: 7, height: 0.8, "
                     "angle_deg: 10}, {type: landing, s: 31, length: 8, height: 1.5, "
                     "angle_deg: 14}]}\n")
    surf = road.surface
    assert surf.height_slope(26.9)[1] == pytest.approx(math.tan(math.radians(10.0)))
    assert surf.height_slope(29.0) == (0.8, 0.0)
    assert surf.height_slope(50.0)[0] == pytest.approx(-0.7)
    with pytest.raises(ValueError) as exc:
        load_road({"segments": [{"type": "straight", "length": 100}], "speed": 12,
                   "surface": {"features": [
                       {"type": "takeoff", "s": 20, "length": 7, "height": 0.8, "angle": 10},
                       {"type": "takeoff", "s": 40, "length": 7, "height": 3.0,
                        "angle_deg": 10}]}})
    msg = str(exc.value)
    assert "surface feature 0: needs type, s, length, height and, for takeoff and " \
           "landing, angle_deg (unknown key(s) angle; known: type, s, length, height, " \
           "angle_deg)" in msg
    assert "surface feature 1: " in msg and "got 3 m" in msg
