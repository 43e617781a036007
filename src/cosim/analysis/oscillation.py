"""Oscillation of a ride signal about its slow trend: size, amplitude and decay.

A ride's roll after the turn-in is a slow trend (the roll into the turn and held) with
an oscillation on it (the rider-motorcycle system settling). Both measures here take the
trend as the centred moving mean over ``window`` seconds (1.5 s: longer than the
oscillation's period of 1-2 s, shorter than the trend) and look at the residual:

- :func:`oscillation_std`: the standard deviation of the residual (the acceptance
  rides' "oscillation after the turn-in", docs/road_and_control.md);
- :func:`fit_damped_oscillation`: the residual's half-cycle peaks fitted by an
  exponential envelope A e^(-sigma (t - t0)): amplitude, decay rate, frequency, log
  decrement. For x = trend + A e^(-sigma t) sin(omega t + phi) with a trend the moving
  mean passes unchanged (a straight line) the fit is exact up to the sampling: the
  moving mean is linear and time-invariant, so the residual is the same damped
  sinusoid times the filter's gain 1 - sinh(n s h / 2) / (n sinh(s h / 2)),
  s = -sigma + i omega, which the amplitude is divided by.

Signals in their own unit (rad, m), times in s.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

import numpy as np
import pandas as pd

WINDOW = 1.5  #: s, the moving mean that is the trend
FLOOR = 0.02  #: the envelope fit stops at a peak below this fraction of the largest


def window_samples(window: float, dt: float) -> int:
    """The odd number of samples of a centred moving mean ``window`` s long at step ``dt``."""
    return 2 * int(round(window / (2.0 * dt))) + 1


def centred_moving_mean(x: np.ndarray, n: int) -> np.ndarray:
    """The mean of the ``n`` (odd) samples centred on each sample; NaN within n // 2
    samples of either end, where the window does not fit."""
    x = np.asarray(x, float)
    out = np.full(x.shape, np.nan)
    m = n // 2
    if x.size >= n:
        c = np.concatenate([[0.0], np.cumsum(x)])
        out[m:x.size - m] = (c[n:] - c[:-n]) / n
    return out


def oscillation_std(x: np.ndarray, n: int) -> float:
    """Standard deviation of ``x`` about its centred moving mean over ``n`` samples,
    leaving out the first and last ``n`` samples (where the mean is still in the start
    transient); NaN when too short."""
    x = np.asarray(x, float)
    if x.size <= 2 * n:
        return math.nan
    residual = x - centred_moving_mean(x, n)
    return float(np.std(residual[n:-n]))


@dataclass(frozen=True)
class DampedOscillation:
    """The exponential envelope fitted to an oscillation: A e^(-decay_rate (t - t0)).

    ``amplitude`` at ``t0`` (signal unit), ``decay_rate`` sigma (1/s, > 0 decays, < 0
    grows), ``frequency`` the damped frequency (Hz), ``log_decrement`` sigma times the
    period (the ln ratio of successive same-sign peaks), ``damping_ratio``
    sigma / sqrt(sigma^2 + omega^2), ``peaks`` the half-cycle peaks fitted,
    ``first_peak`` the residual's |value| at the first of them (as recorded, no model).
    """

    amplitude: float
    decay_rate: float
    frequency: float
    log_decrement: float
    damping_ratio: float
    t0: float
    peaks: int
    first_peak: float = math.nan

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


NO_FIT = DampedOscillation(math.nan, math.nan, math.nan, math.nan, math.nan, math.nan, 0)


def residual(time: np.ndarray, x: np.ndarray, window: float = WINDOW) -> np.ndarray:
    """``x`` minus its centred moving mean over ``window`` s (NaN near the ends)."""
    t = np.asarray(time, float)
    n = window_samples(window, float(np.median(np.diff(t))))
    return np.asarray(x, float) - centred_moving_mean(x, n)


def residual_amplitude(time: np.ndarray, x: np.ndarray, start: float,
                       window: float = WINDOW) -> float:
    """max |residual| about the moving mean over the samples from ``start`` on that have
    a full window (signal unit; NaN when none): the oscillation left at the end."""
    t = np.asarray(time, float)
    r = residual(t, x, window)
    keep = (t >= start - 1e-9) & np.isfinite(r)
    return float(np.max(np.abs(r[keep]))) if keep.any() else math.nan


def _zero_crossings(t: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Indices i with a sign change between r[i] and r[i + 1], and their times (linear)."""
    s = np.signbit(r)
    idx = np.nonzero(s[1:] != s[:-1])[0]
    tz = t[idx] - r[idx] * (t[idx + 1] - t[idx]) / (r[idx + 1] - r[idx])
    return idx, tz


def _half_cycle_peaks(t: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                             np.ndarray]:
    """Time and |value| of the largest |r| between successive zero crossings (parabola
    through the three samples about it), and the crossing times."""
    idx, tz = _zero_crossings(t, r)
    tp, ap = [], []
    for a, b in zip(idx[:-1], idx[1:], strict=True):
        seg = np.abs(r[a + 1:b + 1])
        k = a + 1 + int(np.argmax(seg))
        if 0 < k < r.size - 1:
            y0, y1, y2 = abs(r[k - 1]), abs(r[k]), abs(r[k + 1])
            den = y0 - 2.0 * y1 + y2
            d = 0.5 * (y0 - y2) / den if den != 0.0 else 0.0
            d = min(max(d, -0.5), 0.5)
            tp.append(t[k] + d * (t[k + 1] - t[k]))
            ap.append(y1 - 0.25 * (y0 - y2) * d)
        else:
            tp.append(t[k])
            ap.append(abs(r[k]))
    return np.asarray(tp), np.asarray(ap), tz


def moving_mean_gain(sigma: float, omega: float, n: int, dt: float) -> float:
    """|1 - M(s)|, M(s) = sinh(n s dt / 2) / (n sinh(s dt / 2)), s = -sigma + i omega:
    the factor by which removing the centred n-sample moving mean scales a damped
    sinusoid e^(st)."""
    s = complex(-sigma, omega)
    mean = np.sinh(n * s * dt / 2.0) / (n * np.sinh(s * dt / 2.0))
    return float(abs(1.0 - mean))


def fit_damped_oscillation(time: np.ndarray, x: np.ndarray, window: float = WINDOW,
                           start: float | None = None, end: float | None = None,
                           min_peaks: int = 3, floor: float = FLOOR) -> DampedOscillation:
    """Amplitude and decay of the oscillation of ``x`` about its moving mean.

    The residual about the centred moving mean over ``window`` s (the whole record is
    filtered; then the samples with ``start <= t <= end`` and a full window are kept);
    one peak per half cycle (between zero crossings), up to the first peak below
    ``floor`` times the largest before it (the oscillation has died into the trend's
    own wiggle); ln|peak| fitted by a straight line in time (least squares): the decay
    rate; the damped frequency from a line through the crossing times between the
    fitted peaks. The amplitude is the envelope at ``t0``, the first fitted peak, with
    the peak's offset from the envelope (omega / sqrt(omega^2 + sigma^2)) and the
    moving mean's gain taken out. Fewer than ``min_peaks`` half cycles: NaN but for
    ``t0``, ``peaks`` and ``first_peak`` (``NO_FIT`` when there is none).
    """
    t = np.asarray(time, float)
    x = np.asarray(x, float)
    dt = float(np.median(np.diff(t))) if t.size > 1 else math.nan
    if not math.isfinite(dt) or dt <= 0.0:
        return NO_FIT
    n = window_samples(window, dt)
    res = residual(t, x, window)
    keep = np.isfinite(res)
    if start is not None:
        keep &= t >= start - 1e-9
    if end is not None:
        keep &= t <= end + 1e-9
    t, r = t[keep], res[keep]
    if t.size < 3:
        return NO_FIT
    tp, ap, tz = _half_cycle_peaks(t, r)
    if ap.size and ap.max() <= 1e-9 * np.max(np.abs(x[np.isfinite(x)])):
        return NO_FIT  # the residual of a trend the moving mean follows: rounding only
    below = np.nonzero(ap < floor * np.maximum.accumulate(ap))[0] if ap.size else []
    last = int(below[0]) if len(below) else ap.size
    tp, ap, tz = tp[:last], ap[:last], tz[:last + 1]
    if tp.size < max(min_peaks, 2):
        return NO_FIT if not tp.size else replace(NO_FIT, t0=float(tp[0]), peaks=int(tp.size),
                                                  first_peak=float(ap[0]))
    slope, intercept = np.polyfit(tp - tp[0], np.log(ap), 1)
    sigma = -float(slope)
    half_period = float(np.polyfit(np.arange(tz.size), tz, 1)[0])
    omega = math.pi / half_period
    envelope = math.exp(intercept) * math.hypot(1.0, sigma / omega)
    amplitude = envelope / moving_mean_gain(sigma, omega, n, dt)
    return DampedOscillation(amplitude=amplitude, decay_rate=sigma,
                             frequency=omega / (2.0 * math.pi),
                             log_decrement=sigma * 2.0 * half_period,
                             damping_ratio=sigma / math.hypot(sigma, omega),
                             t0=float(tp[0]), peaks=int(tp.size), first_peak=float(ap[0]))


def turn_figures(data: pd.DataFrame, s_turn: float = 115.0, v: float = 15.0,
                 window: float = WINDOW) -> dict[str, float]:
    """A ride's figures after a turn-in at arc length ``s_turn`` (m) ridden at ``v``
    (m/s): r.m.s. and max |lateral offset| (m) from 2 s after it; the oscillation of
    roll (deg) and of the lateral offset (m) about their moving mean from it on
    (:func:`oscillation_std`). Columns ``time``, ``road.s``, ``road.lateral_offset``,
    ``motorcycle.roll``."""
    s = data["road.s"].to_numpy()
    lat = data["road.lateral_offset"].to_numpy()
    roll = np.degrees(data["motorcycle.roll"].to_numpy())
    after, turn = s > s_turn + 2.0 * v, s > s_turn
    n = window_samples(window, float(np.median(np.diff(data["time"].to_numpy()))))
    return {"rms": math.sqrt(np.mean(lat[after] ** 2)), "max": float(np.max(np.abs(lat[after]))),
            "roll_osc": oscillation_std(roll[turn], n), "lat_osc": oscillation_std(lat[turn], n)}
