"""The jump measures of ``cosim.analysis.jump`` on series with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cosim.analysis.jump import G, ballistic_time, flights, seat_regained, topout_travel


def test_flights_are_the_samples_with_both_loads_zero():
    t = np.arange(10) * 0.01
    front = np.array([1, 0, 0, 0, 0, 5, 1, 0, 0, 0], float)
    rear = np.array([1, 1, 0, 0, 0, 0, 1, 0, 1, 0], float)
    fl = flights(t, front, rear)
    assert [(f.i_take_off, f.i_touch_down) for f in fl] == [(2, 5), (7, 8)]  # last open
    assert fl[0].duration == pytest.approx(0.03)


def test_ballistic_time_closed_form():
    v = 2.0
    assert ballistic_time(v, 0.0) == pytest.approx(2 * v / G, rel=1e-15)  # same height
    t = ballistic_time(v, -0.5)  # lands 0.5 m lower: z(t) = v t - g t^2 / 2 = -0.5
    assert v * t - 0.5 * G * t * t == pytest.approx(-0.5, abs=1e-12)
    assert t > 2 * v / G
    with pytest.raises(ValueError, match="never reaches 1.0 m"):
        ballistic_time(v, 1.0)


def test_seat_regained_for_good():
    t = np.arange(8) * 0.1
    seat = np.array([-5, 0, 0, -3, 0, -4, -5, -5], float)
    assert seat_regained(t, seat, 0.1) == pytest.approx(0.5)  # the bounce at 0.3 s: no
    assert seat_regained(t, seat, 0.55) == pytest.approx(0.6)
    assert seat_regained(t, np.append(seat[:-1], 0.0), 0.1) is None


def test_topout_travel():
    assert topout_travel(500.0, 2e4, 5e5) == pytest.approx(-500.0 / 5.2e5)
    assert math.isclose(topout_travel(0.0, 1.0, 1.0), 0.0, abs_tol=0.0)
