"""The weave study's claims against independent answers (slow: the FMUs at 1 ms).

- the motorcycle alone (configs/studies/weave_machine.yaml: lumped rigid rider, RK4 at
  1 ms, a steering torque pulse at 60 m/s): the weave that cosim.studies.weave
  identifies from the transient is the linear weave eigenvalue of ``cosim stability``
  for both machines (nominal and firm steering damper);
- the coupled ride after the hip shake (configs/studies/weave.yaml, strength 2): the
  identified decay rate and frequency agree with a second algorithm on the same record,
  the envelope and phase of the band-passed steer angle's analytic signal (Hilbert
  transform);
- a ride that falls (firm steering damper, strength 0.5) ends as status ``terminated``
  with the fall as its reason, not as an error, and its weave grows (zeta < 0).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.signal import butter, hilbert, sosfiltfilt

import cosim
from cosim.studies import weave

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def built(fmu_dir, project_fmus):
    for name in ("motorcycle", "rider_body", "rider_controller", "road_sensor",
                 "signal_source"):
        project_fmus(name)
    return fmu_dir


@pytest.mark.parametrize("damper", [6.0, 10.0])
def test_machine_alone_weave_is_the_linear_eigenvalue(built, tmp_path, damper) -> None:
    run = cosim.run(weave.MACHINE_CONFIG, out=tmp_path, sets=[f"steering_damper={damper}"])
    assert run.metadata["status"] == "ok"
    found = weave.identify_weave(run.data, start=weave.PULSE_END + 0.2, end=8.0)
    linear = weave.linear_weave(damper, lumped_rider=True)
    assert found.era.eigenvalue.imag == pytest.approx(linear.imag, rel=1e-3)
    assert found.era.eigenvalue.real == pytest.approx(linear.real, abs=0.01)
    assert found.fit.eigenvalue.real == pytest.approx(linear.real, abs=0.01)


def hilbert_decay(t: np.ndarray, steer: np.ndarray, start: float,
                  end: float) -> tuple[float, float]:
    """(sigma 1/s, f Hz) of the band-passed steer: slope of log envelope and of the
    unwrapped phase of its analytic signal, edges (0.5 s) trimmed."""
    fs = 1.0 / float(np.median(np.diff(t)))
    sos = butter(4, weave.BAND, btype="bandpass", fs=fs, output="sos")
    z = hilbert(sosfiltfilt(sos, steer))
    keep = (t >= start + 0.5) & (t <= end - 0.5)
    sigma = np.polyfit(t[keep], np.log(np.abs(z[keep])), 1)[0]
    omega = np.polyfit(t[keep], np.unwrap(np.angle(z[keep])), 1)[0]
    return float(sigma), float(omega / (2 * math.pi))


def test_coupled_weave_against_the_analytic_signal(built, tmp_path) -> None:
    run = cosim.run(weave.CONFIG, out=tmp_path, sets=["strength=2.0"], stop=11.0)
    assert run.metadata["status"] == "ok"
    found = weave.identify_weave(run.data, weave.FREE_START)
    d = run.data
    sigma, f = hilbert_decay(d["time"].to_numpy(), d["motorcycle.steer"].to_numpy(),
                             found.start, found.end)
    assert found.era.frequency == pytest.approx(f, rel=0.01)
    assert found.era.eigenvalue.real == pytest.approx(sigma, rel=0.15)
    assert found.era.damping_ratio > 0.0  # a strong rider: the shake decays


def test_a_fall_is_a_terminated_ride_with_a_growing_weave(built, tmp_path) -> None:
    run = cosim.run(weave.CONFIG, out=tmp_path, sets=["strength=0.5", "steering_damper=10"])
    assert run.metadata["status"] == "terminated"
    assert "fell" in run.metadata["reason"] or "roll" in run.metadata["reason"]
    found = weave.identify_weave(run.data, weave.FREE_START)
    assert found.era.damping_ratio < 0.0
