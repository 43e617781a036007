"""Rider cascade: signs, feed-forward, and closed-loop rides on a toy motorcycle.

The toy plant is a point mass on an inverted pendulum over a kinematic bicycle with a
first-order steer lag (the arms' joint PIDs turning the bars): roll positive right,
h phi'' = g sin(phi) + v r cos(phi), yaw rate r = v tan(delta) / p, delta' =
(delta_d - delta) / tau_d; speed from drive torque, rolling resistance and drag. It
is not the multibody motorcycle, but it has the two things the cascade must get right:
the unstable capsize-like roll mode and the counter-steer (steer left to lean right).
Its steady turn is tan(phi) = -v^2 kappa / g, the feed-forward's own relation, so the
roll test checks the controller's sign and integral action, not the plant. The gains
here are tuned for the toy (thin tyres, roll loop scaled by (15 / v)^2 as its
kinematic steering asks); the defaults are tuned on the multibody motorcycle
(test_control_motorcycle.py).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from cosim.models.control.pid import PIDGains
from cosim.models.control.rider import RiderControl, RiderControlParams
from cosim.models.road.preview import PreviewSensor
from cosim.models.road.track import SpeedProfile, load_road

TRACKS = Path(__file__).resolve().parents[2] / "configs" / "tracks"
G = 9.81
TOY = RiderControlParams(
    lateral=PIDGains(kp=0.15, ki=0.02, tf=0.1, u_min=-0.6, u_max=0.6, tt=2.0),
    heading=PIDGains(kp=0.5, u_min=-0.6, u_max=0.6),
    roll=PIDGains(kp=0.2, ki=0.05, kd=0.05, u_min=-0.4, u_max=0.4, tt=1.0),
    steer_ff=1.4, roll_speed_exponent=2.0, tyre_crown=0.0)


def toy_ride(track: str, v0: float, T: float, dt: float = 0.01, h: float = 0.6,
             p: float = 1.4, tau_d: float = 0.1, sub: int = 5, roll0: float = 0.0,
             speed: float | None = None) -> dict[str, np.ndarray]:
    road = load_road(TRACKS / track)
    if speed is not None:
        road = type(road)(road.centreline, SpeedProfile.constant(speed), road.surface)
    sensor = PreviewSensor(road.centreline)
    ctl = RiderControl(TOY)
    x = y = psi = dphi = delta = 0.0
    phi = roll0
    v, m, rw = v0, 250.0, 0.3
    rows = []
    for k in range(int(round(T / dt))):
        r = sensor.measure(x, y, psi, v)
        cmd = ctl.step(dt, speed=v, target_speed=road.speed(r.s), roll=phi, roll_rate=dphi,
                       lateral_error=r.lateral_error, heading_error=r.heading_error,
                       curvature=r.curvature)
        rows.append((k * dt, r.s, r.lateral_offset, x, y, phi, delta, v))
        hh = dt / sub
        for _ in range(sub):
            delta += hh * (cmd.steer_desired - delta) / tau_d
            yaw = v * math.tan(delta) / p
            dphi += hh * (G * math.sin(phi) + v * yaw * math.cos(phi)) / h
            phi += hh * dphi
            psi += hh * yaw
            x += hh * v * math.cos(psi)
            y += hh * v * math.sin(psi)
            v += hh * (cmd.drive_torque / rw - 0.3 * v * v - 0.015 * m * G) / m
        assert abs(phi) < 1.2, f"capsized at t = {k * dt:.2f} s"
    a = np.array(rows)
    return {k: a[:, i] for i, k in enumerate(("t", "s", "d", "x", "y", "roll", "steer", "v"))}


def test_signs_and_steady_turn_feed_forward():
    ctl = RiderControl(TOY)
    # aligned on the centre-line of a left turn the sensor reads a heading error of
    # kappa v t_preview (the turn ahead): desired roll = steady-turn roll (left lean < 0)
    cmd = ctl.step(0.01, speed=15.0, target_speed=15.0, roll=0.0, roll_rate=0.0,
                   lateral_error=0.0, heading_error=0.02 * 15.0 * 1.0, curvature=0.02)
    assert cmd.roll_desired == pytest.approx(-math.atan(15.0**2 * 0.02 / G))
    # thick tyres (default t = 0.075 m, h = 0.68 m): Cossalter's correction on top
    phi0 = math.atan(15.0**2 * 0.02 / G)
    thick = RiderControl().steady_roll(15.0, 0.02)
    assert thick == pytest.approx(-(phi0 + math.asin(0.075 * math.sin(phi0) / 0.605)))
    assert math.degrees(phi0 - abs(thick)) == pytest.approx(-2.96, abs=0.01)
    # the path to the left asks for more left lean; more left lean needs a right
    # counter-steer when upright
    a = RiderControl().step(0.01, speed=15.0, target_speed=15.0, roll=0.0, roll_rate=0.0,
                            lateral_error=0.5, heading_error=0.0, curvature=0.0)
    assert a.roll_desired < 0.0
    assert a.steer_desired < 0.0
    b = RiderControl().step(0.01, speed=10.0, target_speed=15.0, roll=0.0, roll_rate=0.0,
                            lateral_error=0.0, heading_error=0.0, curvature=0.0)
    assert b.drive_torque > 0.0 and b.roll_desired == 0.0


def test_steer_limit_and_speed_scheduling():
    p = RiderControlParams()
    lo = RiderControl(p).step(0.01, speed=30.0, target_speed=30.0, roll=0.1, roll_rate=0.0,
                              lateral_error=0.0, heading_error=0.0, curvature=0.0)
    hi = RiderControl(p).step(0.01, speed=15.0, target_speed=15.0, roll=0.1, roll_rate=0.0,
                              lateral_error=0.0, heading_error=0.0, curvature=0.0)
    assert lo.steer_desired == pytest.approx(hi.steer_desired / 2.0)  # (15 / 30)^1
    big = RiderControl(p).step(0.01, speed=15.0, target_speed=15.0, roll=-3.0, roll_rate=0.0,
                               lateral_error=0.0, heading_error=0.0, curvature=0.0)
    assert big.steer_desired == pytest.approx(p.steer_max)


@pytest.mark.parametrize("track,v,R", [("circuit.yaml", 15.0, 50.0),
                                       ("circuit_r100.yaml", 20.0, 100.0)])
def test_toy_circuit_ride_follows_the_turn(track, v, R):
    r = toy_ride(track, v, T=30.0)
    turn = r["s"] > (115.0 if R == 50.0 else 140.0) + 2.0 * v  # 2 s after turn-in
    d = r["d"][turn]
    assert math.sqrt(np.mean(d**2)) < 0.3
    assert np.max(np.abs(d)) < 1.0
    steady = -math.degrees(math.atan(v * v / (G * R)))
    assert math.degrees(r["roll"][-1]) == pytest.approx(steady, abs=2.0)
    assert r["v"][-1] == pytest.approx(v, abs=0.1)


def test_toy_crossover_reaches_the_lane_without_overshoot():
    r = toy_ride("crossover.yaml", 15.0, T=20.0)
    y = r["y"]
    done = r["s"] > 180.0  # 50 m after the lane change
    assert np.max(np.abs(y[done] - 3.5)) < 0.3
    assert np.max(y) < 3.5 + 0.5


def test_toy_straight_stays_upright():
    r = toy_ride("straight.yaml", 20.0, T=10.0)
    assert np.max(np.abs(r["roll"])) < 1e-9  # no disturbance: stays exactly upright
    assert np.max(np.abs(r["d"])) < 1e-9


@pytest.mark.parametrize("v", [10.0, 20.0, 35.0, 50.0])
def test_toy_straight_recovers_from_a_roll_perturbation_at_any_speed(v):
    """Speed scheduling keeps the roll loop's bandwidth: 3 deg initial roll recovered."""
    r = toy_ride("straight.yaml", v, T=12.0, roll0=math.radians(3.0), speed=v)
    late = r["t"] > 8.0
    assert np.max(np.abs(r["roll"][late])) < math.radians(0.5)
    assert np.max(np.abs(r["d"][late])) < 0.3


def test_inner_steer_loop_commands_relative_to_the_measured_steer():
    """Off (default): the command is the desired steer. On: command = steer +
    PID(steer_d - steer), so kp = 1 alone gives the desired steer back, and a larger kp
    pushes past it by (kp - 1) times the steer error; the command limit holds."""
    kw = dict(speed=15.0, target_speed=15.0, roll=0.05, roll_rate=0.0, lateral_error=0.0,
              heading_error=0.0, curvature=0.0, steer=0.01, steer_rate=0.0)
    off = RiderControl().step(0.01, **kw)
    assert off.steer_command == off.steer_desired
    unit = RiderControl(RiderControlParams(steer=PIDGains(kp=1.0))).step(0.01, **kw)
    assert unit.steer_command == pytest.approx(unit.steer_desired, abs=1e-15)
    k3 = RiderControl(RiderControlParams(steer=PIDGains(kp=3.0, kd=0.1))).step(
        0.01, **{**kw, "steer_rate": 0.2})
    e = k3.steer_desired - 0.01
    assert k3.steer_command == pytest.approx(0.01 + 3.0 * e - 0.1 * 0.2, abs=1e-15)
    capped = RiderControl(RiderControlParams(steer=PIDGains(kp=50.0), steer_cmd_max=0.3))
    assert capped.step(0.01, **kw).steer_command == pytest.approx(-0.3)


def test_outer_loops_scheduled_above_their_reference_speed():
    """Above outer_speed_ref v_o the lateral loop's output is scaled by (v_o / v)^m_l and
    the heading loop's by (v / v_o)^m_h; at or below v_o nothing changes."""
    p = RiderControlParams(lateral=PIDGains(kp=0.1), heading=PIDGains(kp=0.9),
                           roll=PIDGains(), heading_preview_time=0.0,
                           outer_speed_ref=20.0, lateral_speed_exponent=3.0,
                           heading_speed_exponent=1.5)
    kw = dict(target_speed=0.0, roll=0.0, roll_rate=0.0, curvature=0.0)
    for v, f_lat, f_head in ((15.0, 1.0, 1.0), (20.0, 1.0, 1.0), (40.0, 0.125, 2**1.5)):
        lat = RiderControl(p).step(0.01, speed=v, lateral_error=1.0, heading_error=0.0, **kw)
        head = RiderControl(p).step(0.01, speed=v, lateral_error=0.0, heading_error=0.1, **kw)
        assert lat.roll_desired == pytest.approx(-0.1 * f_lat, rel=1e-12)
        assert head.roll_desired == pytest.approx(-0.09 * f_head, rel=1e-12)


def test_torque_mode_from_the_roll_loop_or_the_steer_loop():
    """Torque mode, steer loop off: the steering torque is the roll loop's output (a P
    loop: kp (roll_d - roll), roll_d = 0 on a straight), clipped to +-steer_torque_max,
    and desired steer and command are the measured steer. Steer loop on: the roll loop
    gives a desired steer (clipped to steer_max) and the torque is kp_s (steer_d -
    steer) - kd_s steer_rate, clipped."""
    kw = dict(speed=15.0, target_speed=15.0, roll_rate=0.0, lateral_error=0.0,
              heading_error=0.0, curvature=0.0, steer=0.02, steer_rate=0.5)
    roll_p = PIDGains(kp=300.0, u_min=-1e9, u_max=1e9)
    direct = RiderControlParams(roll=roll_p, steer_mode="torque", steer_torque_max=60.0)
    for roll, torque in ((0.1, -30.0), (-0.05, 15.0), (0.3, -60.0), (-0.5, 60.0)):
        cmd = RiderControl(direct).step(0.01, roll=roll, **kw)
        assert cmd.steer_torque == pytest.approx(torque, rel=1e-12)
        assert cmd.steer_desired == cmd.steer_command == 0.02
        assert cmd.roll_desired == 0.0
    servo = RiderControlParams(roll=PIDGains(kp=2.0, u_min=-1.0, u_max=1.0),
                               steer=PIDGains(kp=300.0, kd=20.0, u_min=-1e9, u_max=1e9),
                               steer_mode="torque", steer_torque_max=60.0, steer_max=0.4)
    for roll, steer_d in ((0.05, -0.1), (0.3, -0.4)):
        cmd = RiderControl(servo).step(0.01, roll=roll, **kw)
        assert cmd.steer_desired == pytest.approx(steer_d, rel=1e-12)
        expected = 300.0 * (steer_d - 0.02) - 20.0 * 0.5
        assert cmd.steer_torque == pytest.approx(max(-60.0, min(60.0, expected)), rel=1e-12)
        assert cmd.steer_command == 0.02
