"""PID step responses against closed-form closed loops; derivative filter; anti-windup."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cosim.models.control.pid import PID, PIDGains


def first_order_loop(pid: PID, K: float, tau: float, dt: float, T: float, r: float = 1.0):
    """Plant K / (tau s + 1), exact zero-order-hold discretisation; returns t, y, u."""
    a = math.exp(-dt / tau)
    n = int(round(T / dt))
    y = 0.0
    ts, ys, us = np.arange(n) * dt, np.empty(n), np.empty(n)
    for k in range(n):
        ys[k] = y
        u = pid.update(r - y, dt)
        us[k] = u
        y = a * y + K * (1.0 - a) * u
    return ts, ys, us


def rise_time(t: np.ndarray, y: np.ndarray, final: float) -> float:
    return float(t[np.argmax(y >= 0.9 * final)] - t[np.argmax(y >= 0.1 * final)])


def test_pi_on_first_order_plant_matches_closed_form():
    """Ti = tau cancels the plant pole: y = 1 - exp(-t / tau_cl), tau_cl = tau / (K kp)."""
    K, tau, tau_cl, dt = 2.0, 0.5, 0.1, 1e-4
    kp = tau / (K * tau_cl)
    pid = PID(PIDGains(kp=kp, ki=kp / tau))
    t, y, _ = first_order_loop(pid, K, tau, dt, 1.0)
    exact = 1.0 - np.exp(-t / tau_cl)
    assert np.max(np.abs(y - exact)) < 2e-3  # one-sample delay: O(dt / tau_cl)
    assert rise_time(t, y, 1.0) == pytest.approx(tau_cl * math.log(9.0), rel=0.01)


def test_pd_on_double_integrator_matches_second_order_closed_form():
    """m y'' = u, u = kp e + kd de/dt: y'' + kd y' + kp y = kp r (m = 1)."""
    wn, zeta, dt, T = 4.0, 0.5, 1e-4, 3.0
    pid = PID(PIDGains(kp=wn * wn, kd=2 * zeta * wn))
    n = int(round(T / dt))
    x = v = 0.0
    t = np.arange(n) * dt
    y = np.empty(n)
    for k in range(n):
        y[k] = x
        u = pid.update(1.0 - x, dt)
        x += v * dt + 0.5 * u * dt * dt
        v += u * dt
    wd = wn * math.sqrt(1 - zeta**2)
    exact = 1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta**2)
                                          * np.sin(wd * t))
    assert np.max(np.abs(y - exact)) < 3e-3
    overshoot = y.max() - 1.0
    assert overshoot == pytest.approx(math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2)),
                                      abs=2e-3)  # 16.3 %
    assert t[np.argmax(y)] == pytest.approx(math.pi / wd, abs=5e-3)


def test_derivative_filter_is_first_order_on_a_ramp():
    """kd s / (tf s + 1) on e = t: D(t) = kd (1 - exp(-t / tf)) (backward Euler)."""
    kd, tf, dt = 2.0, 0.05, 1e-4
    pid = PID(PIDGains(kd=kd, tf=tf))
    n = 3000
    d = np.array([pid.update(k * dt, dt) for k in range(n)])
    t = (np.arange(n) - 1) * dt  # the first sample has no derivative
    exact = kd * (1 - np.exp(-np.clip(t, 0, None) / tf))
    assert np.max(np.abs(d[1:] - exact[1:])) < 0.01 * kd


def test_derivative_from_supplied_rate_and_no_first_sample_kick():
    pid = PID(PIDGains(kp=1.0, kd=0.5))
    assert pid.update(1.0, 0.01) == pytest.approx(1.0)  # no kick on the first sample
    assert pid.update(1.0, 0.01, rate=-2.0) == pytest.approx(1.0 - 1.0)


def test_output_limits():
    pid = PID(PIDGains(kp=10.0, u_min=-1.0, u_max=2.0))
    assert pid.update(1.0, 0.01) == 2.0 and pid.saturated
    assert pid.update(-1.0, 0.01) == -1.0
    assert pid.update(0.05, 0.01) == pytest.approx(0.5) and not pid.saturated


def windup_run(tt: float | None, T: float = 15.0):
    """PI on 1 / (s + 1) for a unit step with the output limited to 1.1 (steady u = 1)."""
    pid = PID(PIDGains(kp=1.0, ki=4.0, u_min=-1.1, u_max=1.1, tt=tt))
    return first_order_loop(pid, 1.0, 1.0, 1e-3, T), pid


def test_anti_windup_reduces_overshoot():
    (t, y_none, _), _ = windup_run(tt=1e12)  # back-calculation off: plain limiting
    (_, y_bc, _), _ = windup_run(tt=0.2)
    (_, y_cl, _), _ = windup_run(tt=None)
    os_none, os_bc, os_cl = (float(y.max() - 1.0) for y in (y_none, y_bc, y_cl))
    assert os_none > 0.09  # measured: 10.0 %, back-calculation 2.6 %, clamping 2.3 %
    assert os_bc < 0.5 * os_none
    assert os_cl < 0.5 * os_none
    for y in (y_none, y_bc, y_cl):
        assert y[-1] == pytest.approx(1.0, abs=2e-3)


def test_clamping_holds_the_integrator_while_saturated():
    pid = PID(PIDGains(kp=1.0, ki=1.0, u_min=-1.0, u_max=1.0))
    for _ in range(100):
        pid.update(5.0, 0.01)  # u = 5 + I > 1: saturated, error pushing outwards
    assert pid.integral == 0.0
    pid.update(-0.5, 0.01)  # error back inside: integrates again
    assert pid.integral == pytest.approx(-0.005)


def test_back_calculation_tracks_the_limit():
    """With tt, the saturated loop's integral settles where u_unsat - u_max = ki e tt."""
    tt, e = 0.2, 0.5
    pid = PID(PIDGains(kp=1.0, ki=2.0, u_min=-1.0, u_max=1.0, tt=tt))
    dt = 1e-3
    for _ in range(5000):
        pid.update(e, dt)
    assert pid.u_unsat - 1.0 == pytest.approx(2.0 * e * tt, rel=0.02)


def test_gains_validate():
    with pytest.raises(ValueError, match="u_min 1 > u_max 0"):
        PIDGains(u_min=1, u_max=0)
    with pytest.raises(ValueError, match="tracking time tt must be > 0 s"):
        PIDGains(tt=0.0)


def test_state_round_trip_continues_the_same_outputs():
    """A loop's state (integral, filtered derivative, last error; none before the first
    update) restored into a new loop gives the same outputs, bit for bit, as the loop
    it came from; reset forgets the last error (no derivative kick after it)."""
    gains = PIDGains(kp=1.5, ki=0.7, kd=0.2, tf=0.05, u_min=-1.0, u_max=1.0, tt=0.3)
    a = PID(gains)
    assert a.get_state() == [0.0, 0.0, None]
    errors = np.sin(np.linspace(0.0, 6.0, 40)) * 2.0
    for e in errors[:20]:
        a.update(float(e), 0.01)
    b = PID(gains)
    b.set_state(a.get_state())
    assert [a.update(float(e), 0.01) for e in errors[20:]] == [
        b.update(float(e), 0.01) for e in errors[20:]]
    a.reset(0.1)
    assert a.get_state() == [0.1, 0.0, None]
    assert a.update(0.5, 0.01) == pytest.approx(1.5 * 0.5 + 0.1 + 0.7 * 0.5 * 0.01)
