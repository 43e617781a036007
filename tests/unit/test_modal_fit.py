"""Modal identification (cosim.analysis.modal_fit) against closed-form answers.

- a synthetic record: two channels, a lightly damped 3.7 Hz pair, a well damped 0.9 Hz
  pair and a slow real exponential, with 2 % white noise: ERA and the least-squares
  damped-sinusoid fit recover the eigenvalues and the amplitudes;
- a growing sinusoid (negative damping ratio) and a noise-free single mode (exact);
- the two-mass oscillator FMUs uncoupled (fmus/examples: each mass on its wall spring and
  damper, RK4 inside the step), run through the master: the two modes are the closed-form
  roots of m s^2 + d s + k = 0 of each mass.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import cosim
from cosim.analysis.modal_fit import (
    Mode,
    dominant_mode,
    era,
    fit_damped_sinusoids,
    reconstruct,
)

REPO = Path(__file__).resolve().parents[2]
DT = 0.01
T = np.arange(0.0, 6.0, DT)
WEAVE = complex(-0.3, 2 * math.pi * 3.7)
SLOW = complex(-1.2, 2 * math.pi * 0.9)
REAL = -0.2


def damped(lam: complex, amp: float, phase: float, t: np.ndarray = T) -> np.ndarray:
    return amp * np.exp(lam.real * t) * np.cos(lam.imag * t + phase)


def synthetic(noise: float, seed: int = 1) -> np.ndarray:
    y1 = damped(WEAVE, 0.02, 0.3) + damped(SLOW, 0.01, -1.0) + 0.005 * np.exp(REAL * T)
    y2 = damped(WEAVE, 0.001, 1.3) + damped(SLOW, 0.002, 0.4)
    y = np.column_stack([y1, y2])
    rng = np.random.default_rng(seed)
    return y + noise * y.std(axis=0) * rng.standard_normal(y.shape)


def test_mode_properties() -> None:
    m = Mode(complex(-0.5, 4.0), (1.0,))
    assert m.frequency == pytest.approx(4.0 / (2 * math.pi))
    assert m.natural_frequency == pytest.approx(math.hypot(0.5, 4.0) / (2 * math.pi))
    assert m.damping_ratio == pytest.approx(0.5 / math.hypot(0.5, 4.0))
    assert Mode(complex(0.2, 3.0), (1.0,)).damping_ratio < 0.0
    assert not Mode(complex(-1.0, 0.0), (1.0,)).is_oscillatory


def test_era_exact_on_a_noise_free_single_mode() -> None:
    y = damped(WEAVE, 0.02, 0.3)
    (mode,) = era(y, DT, order=2)
    assert mode.eigenvalue.real == pytest.approx(WEAVE.real, rel=1e-8)
    assert mode.eigenvalue.imag == pytest.approx(WEAVE.imag, rel=1e-10)
    assert mode.amplitude[0] == pytest.approx(0.02, rel=1e-8)


@pytest.mark.parametrize("order", [6, 12, 30])
def test_era_recovers_the_modes_of_a_noisy_record(order: int) -> None:
    y = synthetic(noise=0.02)
    modes = era(y, DT, order)
    weave = dominant_mode(modes, (2.0, 6.0), weights=y.std(axis=0))
    zeta = -WEAVE.real / abs(WEAVE)
    assert weave.frequency == pytest.approx(3.7, rel=1e-4)
    assert weave.damping_ratio == pytest.approx(zeta, rel=0.01)
    assert weave.amplitude[0] == pytest.approx(0.02, rel=0.01)
    assert weave.amplitude[1] == pytest.approx(0.001, rel=0.02)
    slow = dominant_mode(modes, (0.5, 1.5), weights=y.std(axis=0))
    assert slow.frequency == pytest.approx(0.9, rel=2e-3)
    assert slow.damping_ratio == pytest.approx(-SLOW.real / abs(SLOW), rel=0.02)


def test_least_squares_fit_refines_era() -> None:
    y = synthetic(noise=0.02)
    modes = era(y, DT, 12)
    w = y.std(axis=0)
    top = sorted(modes, key=lambda m: -float(np.sum(np.asarray(m.amplitude) / w)))[:3]
    fitted = fit_damped_sinusoids(T, y, [m.eigenvalue for m in top])
    weave = dominant_mode(fitted, (2.0, 6.0), w)
    assert weave.eigenvalue.real == pytest.approx(WEAVE.real, rel=0.01)
    assert weave.eigenvalue.imag == pytest.approx(WEAVE.imag, rel=1e-4)
    real = [m for m in fitted if not m.is_oscillatory]
    assert len(real) == 1 and real[0].eigenvalue.real == pytest.approx(REAL, rel=0.02)
    # the refitted sum explains the record down to the noise (2 % of each channel's std)
    resid = y - reconstruct(T, y, fitted)
    assert np.all(np.std(resid, axis=0) < 0.022 * y.std(axis=0))


def test_growing_mode_has_negative_damping_ratio() -> None:
    lam = complex(0.15, 2 * math.pi * 3.5)
    y = np.column_stack([damped(lam, 1e-3, 0.0), damped(lam, 3e-4, 2.0)])
    y += 0.01 * y.std(axis=0) * np.random.default_rng(3).standard_normal(y.shape)
    weave = dominant_mode(era(y, DT, 8), (2.0, 6.0), y.std(axis=0))
    assert weave.damping_ratio == pytest.approx(-lam.real / abs(lam), rel=0.02)
    assert weave.damping_ratio < 0.0


def test_bad_input_is_refused() -> None:
    with pytest.raises(ValueError, match="at least 8 samples"):
        era(np.zeros(5), DT, 2)
    with pytest.raises(ValueError, match="order 400 not in 1"):
        era(damped(WEAVE, 1.0, 0.0), DT, 400)
    with pytest.raises(ValueError, match="non-finite"):
        era(np.full(50, np.nan), DT, 2)
    with pytest.raises(ValueError, match="no initial eigenvalues"):
        fit_damped_sinusoids(T, damped(WEAVE, 1.0, 0.0), [])


def test_era_on_the_oscillator_fmus_matches_the_closed_form(fmu_dir, tmp_path) -> None:
    """Masses 1 and 2 uncoupled (kc = dc = 0), each released from rest off its
    equilibrium: two independent free modes, roots of m s^2 + d s + k = 0."""
    sets = ["b.kc=0", "b.dc=0", "b.x2_0=0.05", "a.x1_0=0.1"]
    result = cosim.run(REPO / "configs" / "examples" / "oscillator.yaml", out=tmp_path,
                       sets=sets, stop=8.0)
    assert result.ok
    d = result.data
    t = d["time"].to_numpy()
    y = np.column_stack([d["a.x1"].to_numpy(), d["b.x2"].to_numpy()])[::10]  # 10 ms
    modes = era(y, float(t[10] - t[0]), order=4)
    found = sorted((m for m in modes if m.is_oscillatory), key=lambda m: m.frequency)
    # wall_mass and coupled_mass defaults: m1 = 1, k1 = 40, d1 = 0.2; m2 = 1, k2 = 20, d2 = 0.1
    for mode, (m, k, c) in zip(found, ((1.0, 20.0, 0.1), (1.0, 40.0, 0.2)), strict=True):
        root = complex(np.roots([m, c, k])[0])
        root = complex(root.real, abs(root.imag))
        assert mode.eigenvalue.real == pytest.approx(root.real, rel=1e-4)
        assert mode.eigenvalue.imag == pytest.approx(root.imag, rel=1e-7)
    assert found[0].amplitude[1] > 100 * found[0].amplitude[0]  # mass 2's mode on x2
