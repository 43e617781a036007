"""Modal identification from a free transient: frequencies and damping ratios.

Two methods on the same record (samples ``y[k] = y(t0 + k dt)``, one column per
channel, e.g. yaw rate and steer angle after a disturbance):

* :func:`era`: the eigensystem realisation algorithm (Juang and Pappa 1985, J. Guidance
  8(5) 620-627) applied to a free response: the record is read as the impulse response
  of ``x[k+1] = A x[k]``, ``y[k] = C x[k]`` from ``x[0]``. The block Hankel matrix of the
  samples is factored by SVD, truncated to ``order`` states, and the shifted Hankel
  matrix gives ``A``; the continuous eigenvalues are ``ln(z) / dt``. Each channel is
  scaled by its r.m.s. first, so that channels in different units count alike.
* :func:`fit_damped_sinusoids`: a nonlinear least-squares fit of the record by a sum of
  damped sinusoids and real exponentials (variable projection: for given eigenvalues
  the amplitudes of every channel are a linear least-squares solution), started from
  ERA's eigenvalues: a second, independent estimate of the same modes.

A mode is an eigenvalue ``lambda = sigma + j omega`` (1/s): damped frequency
``omega / 2 pi`` (Hz), damping ratio ``zeta = -sigma / |lambda|`` (negative: growing).
:func:`dominant_mode` picks the mode of largest amplitude in a frequency band.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Mode:
    """One mode of a free response.

    ``eigenvalue`` (1/s, Im >= 0); ``amplitude``: per channel, the initial amplitude of
    the mode's part of the record (channel units; for a complex pair the amplitude of
    the real oscillation, twice the modulus of one eigenvector's part).
    """

    eigenvalue: complex
    amplitude: tuple[float, ...]

    @property
    def frequency(self) -> float:
        """Damped frequency (Hz)."""
        return abs(self.eigenvalue.imag) / (2.0 * math.pi)

    @property
    def natural_frequency(self) -> float:
        """Undamped natural frequency |lambda| / 2 pi (Hz)."""
        return abs(self.eigenvalue) / (2.0 * math.pi)

    @property
    def damping_ratio(self) -> float:
        """zeta = -Re(lambda) / |lambda| (1 for a decaying real mode, < 0 growing)."""
        mag = abs(self.eigenvalue)
        return -self.eigenvalue.real / mag if mag > 0.0 else 0.0

    @property
    def is_oscillatory(self) -> bool:
        return self.eigenvalue.imag > 0.0


def _as_channels(signals: np.ndarray | Sequence[float]) -> np.ndarray:
    y = np.asarray(signals, dtype=float)
    if y.ndim == 1:
        y = y[:, None]
    if y.ndim != 2 or y.shape[0] < 8:
        raise ValueError(f"expected samples x channels with at least 8 samples, got shape "
                         f"{y.shape}")
    if not np.all(np.isfinite(y)):
        raise ValueError("the record holds non-finite samples")
    return y


def _scales(y: np.ndarray) -> np.ndarray:
    s = np.sqrt(np.mean(y * y, axis=0))
    return np.where(s > 0.0, s, 1.0)


def _pair_modes(z: np.ndarray, amp: np.ndarray, dt: float) -> list[Mode]:
    """Continuous modes (Im >= 0) from discrete eigenvalues ``z`` and per-channel complex
    amplitudes ``amp`` (channels x eigenvalues); conjugates merged."""
    modes: list[Mode] = []
    for i, zi in enumerate(z):
        if abs(zi) == 0.0:
            continue
        lam = complex(np.log(complex(zi))) / dt
        if lam.imag < -1e-9 * max(1.0, abs(lam)):
            continue  # the conjugate of a pair, listed with its partner
        if abs(lam.imag) <= 1e-9 * max(1.0, abs(lam)):
            if zi.real < 0.0:
                continue  # a negative real discrete pole: no continuous counterpart
            modes.append(Mode(complex(lam.real, 0.0), tuple(float(a) for a in np.abs(amp[:, i]))))
        else:
            modes.append(Mode(lam, tuple(float(a) for a in 2.0 * np.abs(amp[:, i]))))
    return sorted(modes, key=lambda m: (m.frequency, m.eigenvalue.real))


def era(signals: np.ndarray | Sequence[float], dt: float, order: int,
        rows: int | None = None) -> list[Mode]:
    """Modes of a free response by the eigensystem realisation algorithm.

    ``signals``: samples x channels (or one channel) every ``dt`` s from the start of
    the free response; ``order``: the number of states kept (twice the number of
    oscillatory modes expected, plus the real ones; more is harmless, the extra modes
    come out with small amplitudes); ``rows``: block rows of the Hankel matrix (default
    a third of the samples). Returns the modes sorted by frequency.
    """
    y = _as_channels(signals)
    if dt <= 0.0:
        raise ValueError(f"dt must be > 0 s, got {dt}")
    n, p = y.shape
    scale = _scales(y)
    ys = y / scale
    r = rows if rows is not None else max(2, n // 3)
    c = n - r
    if order < 1 or order > min(r * p, c):
        raise ValueError(f"order {order} not in 1..{min(r * p, c)} for {n} samples "
                         f"({r} block rows of {p} channels)")
    idx = np.arange(r)[:, None] + np.arange(c)[None, :]
    h0 = ys[idx].transpose(0, 2, 1).reshape(r * p, c)      # block (i, j) = y[i + j]
    h1 = ys[idx[:, :-1] + 1].transpose(0, 2, 1).reshape(r * p, c - 1)
    u, s, vt = np.linalg.svd(h0[:, :-1], full_matrices=False)
    u, s, vt = u[:, :order], s[:order], vt[:order]
    if s[-1] <= s[0] * 1e-14:
        log.debug("ERA: order %d beyond the record's numerical rank", order)
    root = np.sqrt(s)
    a = (u.T @ h1 @ vt.T) / root[:, None] / root[None, :]
    cmat = (u[:p] * root[None, :]) * scale[:, None]           # back to channel units
    x0 = root * vt[:, 0]
    z, w = np.linalg.eig(a)
    q = np.linalg.solve(w, x0.astype(complex))
    amp = (cmat @ w) * q[None, :]
    return _pair_modes(z, amp, dt)


def _basis(t: np.ndarray, sigmas: np.ndarray, omegas: np.ndarray, n_real: int) -> np.ndarray:
    cols = []
    for k, (sg, om) in enumerate(zip(sigmas, omegas, strict=True)):
        e = np.exp(sg * t)
        if k < n_real:
            cols.append(e)
        else:
            cols.extend((e * np.cos(om * t), e * np.sin(om * t)))
    return np.column_stack(cols)


def fit_damped_sinusoids(t: np.ndarray | Sequence[float], signals: np.ndarray | Sequence[float],
                         initial: Sequence[complex]) -> list[Mode]:
    """Least-squares fit of ``signals`` (samples x channels at times ``t``, s) by
    sum_k exp(sigma_k t) (a_k cos omega_k t + b_k sin omega_k t) per channel, with the
    eigenvalues shared by the channels, started from ``initial`` (1/s; Im > 0 a
    damped sinusoid, Im = 0 a real exponential). Returns the fitted modes sorted by
    frequency (amplitudes at the record's first time)."""
    y = _as_channels(signals)
    tt = np.asarray(t, dtype=float)
    if tt.shape != (y.shape[0],):
        raise ValueError(f"{tt.size} times for {y.shape[0]} samples")
    tt = tt - tt[0]
    scale = _scales(y)
    ys = y / scale
    init = sorted((complex(lam) for lam in initial), key=lambda lam: abs(lam.imag) > 0)
    if not init:
        raise ValueError("no initial eigenvalues")
    n_real = sum(1 for lam in init if lam.imag == 0.0)
    sig0 = np.array([lam.real for lam in init])
    om0 = np.array([abs(lam.imag) for lam in init])
    fs = 1.0 / float(np.median(np.diff(tt)))
    span = tt[-1] if tt[-1] > 0 else 1.0

    def unpack(theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        k = len(init)
        return theta[:k], np.concatenate([np.zeros(n_real), theta[k:]])

    def residual(theta: np.ndarray) -> np.ndarray:
        sg, om = unpack(theta)
        basis = _basis(tt, sg, om, n_real)
        coef, *_ = np.linalg.lstsq(basis, ys, rcond=None)
        return (basis @ coef - ys).ravel()

    theta0 = np.concatenate([sig0, om0[n_real:]])
    rate = 50.0 / span + 2.0 * math.pi * fs
    lo = np.concatenate([np.full(len(init), -rate), np.full(len(om0) - n_real, 1e-6)])
    hi = np.concatenate([np.full(len(init), rate), np.full(len(om0) - n_real, math.pi * fs)])
    sol = least_squares(residual, np.clip(theta0, lo + 1e-12, hi - 1e-12), bounds=(lo, hi),
                        x_scale="jac", xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=2000)
    sg, om = unpack(sol.x)
    basis = _basis(tt, sg, om, n_real)
    coef, *_ = np.linalg.lstsq(basis, ys, rcond=None)
    coef = coef * scale[None, :]
    modes, row = [], 0
    for k in range(len(init)):
        if k < n_real:
            modes.append(Mode(complex(sg[k], 0.0), tuple(float(abs(c)) for c in coef[row])))
            row += 1
        else:
            amp = np.hypot(coef[row], coef[row + 1])
            modes.append(Mode(complex(sg[k], om[k]), tuple(float(a) for a in amp)))
            row += 2
    return sorted(modes, key=lambda m: (m.frequency, m.eigenvalue.real))


def dominant_mode(modes: Sequence[Mode], band: tuple[float, float],
                  weights: Sequence[float] | None = None) -> Mode | None:
    """The oscillatory mode with damped frequency in ``band`` (Hz) whose amplitude,
    summed over the channels divided by ``weights`` (e.g. each channel's r.m.s.), is
    largest; None when the band holds none."""
    inside = [m for m in modes if m.is_oscillatory and band[0] <= m.frequency <= band[1]]
    if not inside:
        return None
    w = np.ones(len(inside[0].amplitude)) if weights is None else np.asarray(weights, float)
    return max(inside, key=lambda m: float(np.sum(np.asarray(m.amplitude) / w)))


def reconstruct(t: np.ndarray, signals: np.ndarray, modes: Sequence[Mode]) -> np.ndarray:
    """The least-squares sum of ``modes`` (their eigenvalues, amplitudes refitted) that
    best matches ``signals`` at times ``t``: for the goodness of fit of an identification."""
    y = _as_channels(signals)
    tt = np.asarray(t, dtype=float) - float(np.asarray(t)[0])
    ordered = sorted(modes, key=lambda m: m.is_oscillatory)
    n_real = sum(1 for m in ordered if not m.is_oscillatory)
    basis = _basis(tt, np.array([m.eigenvalue.real for m in ordered]),
                   np.array([m.eigenvalue.imag for m in ordered]), n_real)
    coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
    return basis @ coef
