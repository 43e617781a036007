"""The motorcycle climbing a ramp with its road inputs held over each communication
step, as a co-simulation feeds them: the road plane passes through the point where the
road was evaluated (``MotorcycleModel.anchor_roads``), so the tyre loads on the ramp's
straight are the closed-form m g cos(theta), at a 10 ms step as at 1 ms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cosim.models.motorcycle.interface import OUTPUTS, OutputEvaluator, initial_state
from cosim.models.motorcycle.model import MotorcycleModel
from cosim.models.motorcycle.params import load_parameters
from cosim.models.road.surface import Feature, RoadSurface

NAMES = list(OUTPUTS)
THETA = math.radians(10.0)
# a 3 m take-off ramp over 20 m: 5.9 m of arc (rho 34.0 m), then 14 m at 10 deg
RAMP = RoadSurface(200.0, None, (Feature("takeoff", 10.0, 20.0, 3.0, THETA),))


def climb(dt: float, substeps: int, v: float = 12.0) -> tuple[np.ndarray, float, float]:
    """(rows of t, front contact x, F_z front, F_z rear), total weight (N), aero lift
    (N): the sport-touring machine with its lumped rider from level running at ``v``
    up the ramp, the road heights and normals evaluated at the contact points of each
    communication point and held over the step (``substeps`` Euler steps)."""
    p = load_parameters("sport_touring", {"lumped_rider": True})
    m = MotorcycleModel(p, substeps=substeps)
    d = m.create_data()
    drive = initial_state(m, d, v)
    ev = OutputEvaluator(m)
    out = ev.core(d)
    i = {n: NAMES.index(n) for n in ("contact_front.x", "contact_rear.x", "speed",
                                      "tyre_front.F_z", "tyre_rear.F_z")}
    rows, t = [], 0.0
    while out[i["contact_rear.x"]] < 28.0:
        for row, name in ((0, "contact_front.x"), (1, "contact_rear.x")):
            d.road[row] = RAMP.height_normal(out[i[name]], 0.0)
        d.drive_torque = drive + 300.0 * (v - out[i["speed"]])  # hold the speed
        m.step(d, dt)
        t += dt
        out = ev.core(d)
        rows.append((t, out[i["contact_front.x"]], out[i["tyre_front.F_z"]],
                     out[i["tyre_rear.F_z"]]))
    mass = sum(b.mass for b in (p.main_frame, p.rider, p.swingarm, p.steering,
                                p.fork_slider)) + p.front_wheel.mass + p.rear_wheel.mass
    lift = 0.5 * p.aero.rho * p.aero.ClA * v * v
    return np.array(rows), mass * p.g, lift


@pytest.mark.parametrize("dt,substeps", [(0.001, 1), (0.01, 5)])
def test_tyre_loads_on_the_ramp_straight_are_m_g_cos_theta(dt, substeps):
    """Measured: the sum of the normal loads over the last 4 m of the straight (both
    wheels on it, the arc's transient decayed) 1.2e-4 above m g cos(theta) - lift at
    1 ms and 1.1e-4 at 10 ms. Without the anchor (the plane through the held height
    under the moving tyre) it was 21 % low at 1 ms (the tyre's damper took the climb
    for a separation) and zero at 10 ms (airborne on the ramp)."""
    rows, weight, lift = climb(dt, substeps)
    on = (rows[:, 1] > 26.0) & (rows[:, 1] < 29.9)  # front on the last 4 m of the straight
    assert on.sum() * dt > 0.25
    total = rows[on, 2] + rows[on, 3]
    assert np.min(total) > 0.0  # never airborne on the ramp
    assert np.mean(total) == pytest.approx(weight * math.cos(THETA) - lift, rel=1e-3)


def test_centre_of_mass_output_is_the_mass_weighted_sum():
    """``com_*`` at the design configuration (rear contact at the origin) equals the
    hand sum of the parameter set's body masses and centres (``static_design``), and
    ``com_v_*`` a pure translation's velocity."""
    from cosim.models.motorcycle.model import static_design

    p = load_parameters("sport_touring", {"lumped_rider": True})
    m = MotorcycleModel(p)
    d = m.create_data()
    d.v[0:3] = (3.0, -1.0, 0.5)  # main frame translating (its axes = world here)
    m.kinematics(d, d.q, d.v, d.z)
    com = OutputEvaluator(m).com(d)
    assert com[:3] == pytest.approx(static_design(p).com, abs=1e-12)
    assert com[3:] == pytest.approx((3.0, -1.0, 0.5), abs=1e-12)


def rough_ride(dt: float, substeps: int, lag: int) -> tuple[float, float, float]:
    """(front tyre off-road fraction, std of its load (N), std of the main frame's
    vertical acceleration (m/s2)) over 2-12 s of the lumped-rider machine at 20 m/s on
    ISO 8608 class D (seed 1), the road evaluated at the contact points of ``lag``
    communication points before the step (1: as under the Jacobi master)."""
    from cosim.models.road.surface import RoughnessParams

    surf = RoadSurface(600.0, RoughnessParams("D", seed=1, fade_in=10.0))
    p = load_parameters("sport_touring", {"lumped_rider": True})
    m = MotorcycleModel(p, substeps=substeps)
    d = m.create_data()
    drive = initial_state(m, d, 20.0)
    ev = OutputEvaluator(m)
    out = ev.core(d)
    i = {n: NAMES.index(n) for n in ("contact_front.x", "contact_rear.x", "speed",
                                      "tyre_front.F_z")}
    seen = [(out[i["contact_front.x"]], out[i["contact_rear.x"]])]
    fz, z = [], []
    for k in range(round(12.0 / dt)):
        xs = seen[max(0, len(seen) - 1 - lag)]
        for row in (0, 1):
            d.road[row] = surf.height_normal(xs[row], 0.0)
        d.drive_torque = drive + 150.0 * (20.0 - out[i["speed"]])
        m.step(d, dt)
        out = ev.core(d)
        seen.append((out[i["contact_front.x"]], out[i["contact_rear.x"]]))
        if (k + 1) * dt > 2.0:
            fz.append(out[i["tyre_front.F_z"]])
            z.append(float(d.q[2]))
    fz_a = np.array(fz)
    acc = np.diff(np.array(z), 2) / dt**2
    return float(np.mean(fz_a == 0.0)), float(fz_a.std()), float(acc.std())


@pytest.mark.slow
def test_rough_road_at_the_comfort_step():
    """On a class D road at 20 m/s (the comfort study's road) with the road held over
    2.5 ms steps under the Jacobi lag, against the road evaluated every 0.25 ms:
    measured frame vertical acceleration std +0.6 % (the former plane under the tyre:
    -0.2 %), front load std +3.2 % (-5.1 %), front tyre off the road 15.0 % of the
    time (11.9 %; 0.25 ms: 13.8 %). At 10 ms: +23 % on the load std (-24 % before)."""
    off0, fz0, acc0 = rough_ride(0.00025, 1, 0)
    off, fz, acc = rough_ride(0.0025, 5, 1)
    assert acc == pytest.approx(acc0, rel=0.01)
    assert fz == pytest.approx(fz0, rel=0.05)
    assert off == pytest.approx(off0, abs=0.02)
