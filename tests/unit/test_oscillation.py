"""cosim.analysis.oscillation against closed forms: a damped sinusoid on a straight-line
trend (amplitude, decay rate, frequency, log decrement recovered), the moving mean's gain
on e^(st) against the filter applied to it, the standard deviation of a sine whose period
the moving mean spans exactly (A / sqrt 2)."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from cosim.analysis import oscillation as osc

DT = 0.01


def damped(t, amplitude, sigma, f, t1=5.0, phase=0.7, trend=(0.3, 0.02)):
    """trend[0] + trend[1] t + amplitude e^(-sigma (t - t1)) sin(2 pi f t + phase)."""
    return (trend[0] + trend[1] * t
            + amplitude * np.exp(-sigma * (t - t1)) * np.sin(2 * np.pi * f * t + phase))


@pytest.mark.parametrize("sigma,f", [(0.4, 0.8), (0.1, 1.3), (1.0, 0.5), (0.0, 0.69),
                                     (-0.05, 0.6)])
def test_damped_sinusoid_on_a_trend_recovered(sigma, f):
    t = np.arange(0.0, 20.0, DT)
    fit = osc.fit_damped_oscillation(t, damped(t, 0.05, sigma, f), start=5.0)
    omega = 2 * math.pi * f
    assert fit.amplitude == pytest.approx(0.05 * math.exp(-sigma * (fit.t0 - 5.0)), rel=1e-3)
    assert fit.decay_rate == pytest.approx(sigma, abs=1e-5)
    assert fit.frequency == pytest.approx(f, rel=1e-5)
    assert fit.log_decrement == pytest.approx(sigma / f, abs=1e-5)
    assert fit.damping_ratio == pytest.approx(sigma / math.hypot(sigma, omega), abs=1e-6)
    assert fit.peaks >= 3
    assert 5.0 <= fit.t0 < 5.0 + 1.0 / f  # the first half-cycle peak after the start


def test_fit_stops_where_the_oscillation_has_died():
    """A decay from 0.05 over 25 s (to 3e-9) on a steady wiggle of 1e-5 (an undamped sine
    at 1.1 Hz): the fit keeps the peaks above 2 % of the first (>= 1e-3, each off by
    at most 1 % from the wiggle, so ln|peak| by 0.01 and the slope over the ~6 s they
    span by under 0.004 1/s); without the floor it fits the wiggle too."""
    t = np.arange(0.0, 30.0, DT)
    x = damped(t, 0.05, 0.6, 0.7) + 1e-5 * np.sin(2 * np.pi * 1.1 * t)
    fit = osc.fit_damped_oscillation(t, x, start=5.0)
    assert fit.decay_rate == pytest.approx(0.6, abs=0.004)
    assert fit.peaks <= 2 * 0.7 * math.log(1 / 0.02) / 0.6 + 1
    no_floor = osc.fit_damped_oscillation(t, x, start=5.0, floor=0.0)
    assert abs(no_floor.decay_rate - 0.6) > 0.1


def test_no_oscillation_no_fit():
    t = np.arange(0.0, 10.0, DT)
    fit = osc.fit_damped_oscillation(t, 0.2 + 0.01 * t, start=2.0)
    assert fit.peaks == 0 and math.isnan(fit.amplitude) and math.isnan(fit.decay_rate)
    assert math.isnan(osc.fit_damped_oscillation(t[:5], t[:5]).decay_rate)
    # fewer half cycles than asked for: no decay, the first peak kept (a sine of period
    # 1.51 s, which the 151-sample mean removes entirely: its peak A)
    sine = 2.0 * np.sin(2 * np.pi * t / 1.51)
    fit = osc.fit_damped_oscillation(t, sine, start=2.0, min_peaks=1000)
    assert math.isnan(fit.decay_rate) and fit.peaks > 0
    assert fit.first_peak == pytest.approx(2.0, rel=1e-3)


def test_moving_mean_against_a_loop():
    rng = np.random.default_rng(3)
    x = rng.normal(size=400)
    n = 31
    mean = osc.centred_moving_mean(x, n)
    loop = [np.mean(x[i - n // 2:i + n // 2 + 1]) for i in range(n // 2, x.size - n // 2)]
    assert np.all(np.isnan(mean[:n // 2])) and np.all(np.isnan(mean[-(n // 2):]))
    assert np.allclose(mean[n // 2:x.size - n // 2], loop, atol=1e-12)
    assert osc.window_samples(1.5, 0.01) == 151


@pytest.mark.parametrize("sigma,f", [(0.0, 1.0), (0.8, 0.41), (0.3, 2.0)])
def test_moving_mean_gain_is_the_filter_on_e_st(sigma, f):
    t = np.arange(0.0, 10.0, DT)
    s = complex(-sigma, 2 * math.pi * f)
    z = np.exp(s * t)
    n = osc.window_samples(1.5, DT)
    r = z - (osc.centred_moving_mean(z.real, n) + 1j * osc.centred_moving_mean(z.imag, n))
    ratio = np.abs(r[n:-n] / z[n:-n])
    assert np.allclose(ratio, osc.moving_mean_gain(sigma, 2 * math.pi * f, n, DT), rtol=1e-9)


def test_std_of_a_sine_the_window_spans():
    """A sine of period 1.51 s (151 samples) on a straight line: the moving mean over 151
    samples is the line, so over the 6 whole periods kept the oscillation's standard
    deviation is A / sqrt 2 and its max |residual| A."""
    t = np.arange(151 * 8) * DT
    x = 0.4 + 0.03 * t + 2.0 * np.sin(2 * np.pi * t / 1.51)
    n = osc.window_samples(1.5, DT)
    assert osc.oscillation_std(x, n) == pytest.approx(2.0 / math.sqrt(2), rel=1e-9)
    assert osc.residual_amplitude(t, x, start=6.0) == pytest.approx(2.0, rel=1e-3)
    assert math.isnan(osc.oscillation_std(x[:300], n))


def test_turn_figures_of_a_synthetic_ride():
    """15 m/s, turn-in at s = 115 m (sample 767): lateral offset 1 m up to 2 s after it
    and 0.2 m from then on, so r.m.s. and max are 0.2 m; roll 0 before the turn-in and
    a 2 deg sine of period 1.51 s after it for 8 periods, of which 6 are kept: its
    oscillation is 2 / sqrt 2 deg."""
    k = 767 + 151 * 8
    t = np.arange(k) * DT
    s = 15.0 * t
    turn = s > 115.0
    assert np.argmax(turn) == 767
    lat = np.where(s > 145.0, 0.2, 1.0)
    roll = np.where(turn, np.radians(2.0) * np.sin(2 * np.pi * (t - t[767]) / 1.51), 0.0)
    d = pd.DataFrame({"time": t, "road.s": s, "road.lateral_offset": lat,
                      "motorcycle.roll": roll})
    f = osc.turn_figures(d)
    assert f["rms"] == pytest.approx(0.2, rel=1e-12)
    assert f["max"] == pytest.approx(0.2, rel=1e-12)
    assert f["roll_osc"] == pytest.approx(2.0 / math.sqrt(2), rel=1e-9)
