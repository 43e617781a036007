"""Wobbling masses: small-amplitude free vibration against the analytic linearisation."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from cosim.models.rider.anthropometry import anthropometry
from cosim.models.rider.model import build_model
from cosim.models.rider.params import load_params
from cosim.models.rider.wobbling import spow, wobble_law


@pytest.fixture(scope="module")
def rider():
    return build_model(anthropometry("male", 1.741, 73.0), load_params())


def _free_vibration(rm, seg: str, axis: int, amp: float, h: float, t_end: float):
    """The segment's wobbler on a bone fixed in space (a free-flyer joint on the universe
    with the wobbler's mass and inertia), released from rest at ``amp`` on ``axis``
    (0-2 translation, 3-5 rotation); integrated like RiderBody (semi-implicit Euler,
    implicit linear damping through the armature)."""
    k = rm.wob_segments.index(seg)
    law = rm.wob_law
    jid = rm.wob_joint[seg]
    inertia = rm.model.inertias[jid]
    m = pin.Model()
    j = m.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "w")
    m.appendBodyToJoint(j, inertia, pin.SE3.Identity())
    m.gravity.linear[:] = 0.0
    m.armature[:] = h * np.concatenate((law.k_d[k], law.kr_d[k]))
    d = m.createData()
    row = {f: getattr(law, f)[k : k + 1] for f in ("k_c", "k_cnl", "k_d", "k_dnl", "kr_c",
                                                    "kr_cnl", "kr_d", "kr_dnl")}  # fmt: skip
    one = type(law)(**row, se_ct=law.se_ct, se_dt=law.se_dt, se_cr=law.se_cr,
                    se_dr=law.se_dr, area=law.area[k : k + 1],
                    mass6=law.mass6[k : k + 1])  # fmt: skip
    dx = np.zeros(6)
    dx[axis] = amp
    q = pin.integrate(m, pin.neutral(m), dx)
    v = np.zeros(6)
    n = int(round(t_end / h))
    x = np.empty(n)
    for i in range(n):
        R = pin.Quaternion(q[3:7]).matrix()
        th = pin.log3(R)
        f, t = wobble_law(one, q[None, :3], (R @ v[:3])[None], th[None], v[None, 3:])
        tau = np.concatenate((R.T @ f[0], t[0]))
        a = pin.aba(m, d, q, v, tau)
        v = v + h * a
        q = pin.integrate(m, q, h * v)
        x[i] = q[axis] if axis < 3 else pin.log3(pin.Quaternion(q[3:7]).matrix())[axis - 3]
    return x, (law.k_c[k] if axis < 3 else law.kr_c[k])[axis % 3], inertia


def _frequency_and_damping(x: np.ndarray, h: float) -> tuple[float, float]:
    """Damped frequency (Hz) from zero crossings, damping ratio from the log decrement."""
    s = np.signbit(x)
    idx = np.nonzero(s[1:] != s[:-1])[0]
    tz = (idx + x[idx] / (x[idx] - x[idx + 1])) * h  # interpolated crossing times
    fd = 1.0 / (2.0 * np.mean(np.diff(tz[:6])))
    peaks = [np.abs(x[a:b]).max() for a, b in zip(idx[:-1], idx[1:], strict=True)][:4]
    delta = np.mean(np.log(np.array(peaks[:-1]) / np.array(peaks[1:])))  # per half period
    zeta = (2 * delta) / math.sqrt(4 * math.pi**2 + (2 * delta) ** 2)
    return fd, zeta


@pytest.mark.parametrize(("seg", "axis"), [("thigh_left", 2), ("abdomen", 0), ("thigh_left", 4)])
def test_free_vibration_matches_linearisation(rider, seg: str, axis: int) -> None:
    spec = rider.params.wobble[seg.replace("_left", "")]
    h = 1e-4
    amp = 1e-5 if axis < 3 else 1e-4  # nonlinear terms < 1e-3 of the linear ones
    x, k, inertia = _free_vibration(rider, seg, axis, amp, h, 4.0 / spec.f)
    m_eff = inertia.mass if axis < 3 else inertia.inertia[axis - 3, axis - 3]
    wn = math.sqrt(k / m_eff)
    assert wn / (2 * math.pi) == pytest.approx(spec.f, rel=1e-12)  # parameter derivation
    fd, zeta = _frequency_and_damping(x, h)
    assert zeta == pytest.approx(spec.zeta, rel=0.02)
    assert fd == pytest.approx(spec.f * math.sqrt(1 - spec.zeta**2), rel=0.01)


def test_free_vibration_at_the_1ms_step(rider) -> None:
    """At the FMU's 1 ms step the implicit damping costs a little accuracy: stated bound."""
    spec = rider.params.wobble["thigh"]
    h = 1e-3
    x, _, _ = _free_vibration(rider, "thigh_left", 2, 1e-5, h, 4.0 / spec.f)
    fd, zeta = _frequency_and_damping(x, h)
    assert fd == pytest.approx(spec.f * math.sqrt(1 - spec.zeta**2), rel=0.02)
    assert zeta == pytest.approx(spec.zeta, rel=0.10)


def test_law_is_odd_and_sign_preserving(rider) -> None:
    rng = np.random.default_rng(4)
    law = rider.wob_law
    n = law.k_c.shape[0]
    args = [rng.normal(scale=s, size=(n, 3)) for s in (0.03, 0.5, 0.3, 4.0)]
    f1, t1 = wobble_law(law, *args)
    f2, t2 = wobble_law(law, *[-a for a in args])
    np.testing.assert_allclose(f2, -f1)
    np.testing.assert_allclose(t2, -t1)
    np.testing.assert_allclose(spow(np.array([-2.0, 3.0]), 2.0), [-4.0, 9.0])
    np.testing.assert_allclose(spow(np.array([-2.0, 3.0]), 1.5), [-(2**1.5), 3**1.5])
    # pure displacement: linear plus cubic hardening, equal at x_nl
    x_nl = rider.params.nl_ref["x_nl"]
    z = np.zeros((n, 3))
    d = np.zeros((n, 3))
    d[:, 0] = x_nl
    f, _ = wobble_law(law, d, z, z, z)
    np.testing.assert_allclose(f[:, 0], -2 * law.k_c[:, 0] * x_nl, rtol=1e-12)
