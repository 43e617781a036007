"""The rider body's internal step from the stability limit of its laws (issue 10 item 1).

References: the scalar semi-implicit Euler limit k h^2 + 2 (c_e - c_i) h < 4 m against
the spectral radius of the scheme's amplification matrix; the modal limit of the whole
linearised body against the bisected spectral radius of its (286 x 286) amplification
matrix; the nonlinear body stepped just inside and just outside that limit."""

from __future__ import annotations

import numpy as np
import pytest

from cosim.models.rider import stability
from cosim.models.rider.body import PortKinematics, RiderBody
from cosim.models.rider.init import initialise
from cosim.models.rider.params import load_params

PORTS = PortKinematics.at_rest(load_params().ports)
GRID = [("female", 1.52, 50.0), ("female", 1.63, 62.0), ("female", 1.75, 80.0),
        ("male", 1.65, 60.0), ("male", 1.78, 78.0), ("male", 1.90, 100.0)]


@pytest.mark.parametrize("m,k,ce,ci", [(0.3, 2e4, 100.0, 0.0), (1.0, 1e4, 0.0, 0.0),
                                       (2.0, 5e4, 1500.0, 0.0), (0.1, 40.0, 0.5, 3.0),
                                       (1.0, 0.0, 50.0, 0.0), (0.5, 1e5, 10.0, 200.0)])
def test_element_limit_is_where_the_spectral_radius_reaches_one(m, k, ce, ci):
    h = stability.element_limit(m, k, ce, ci)
    M, K, Ce, Ci = (np.array([[x]]) for x in (m, k, ce, ci))
    inside = stability.spectral_radius(stability.amplification(M, K, Ce, Ci, 0.999 * h))
    outside = stability.spectral_radius(stability.amplification(M, K, Ce, Ci, 1.001 * h))
    assert inside <= 1.0 + 1e-12
    assert outside > 1.0 + 1e-6


def test_element_limit_closed_forms():
    assert stability.element_limit(2.0, 8.0) == pytest.approx(1.0)  # omega h = 2
    assert stability.element_limit(1.0, 0.0, 4.0) == pytest.approx(0.5)  # h = 2 m / c
    assert stability.element_limit(1.0, 0.0, 0.0, 4.0) == np.inf


def _seated(gender, stature, mass, strength):
    body = RiderBody(gender, stature, mass, strength, h_max=0.01)
    initialise(body, PORTS)
    return body


@pytest.fixture(scope="module")
def light_weak():
    """The grid's smallest stable step: the 50 kg rider at strength 0.5."""
    return _seated("female", 1.52, 50.0, 0.5)


def test_internal_step_inside_the_exact_linear_limit(light_weak):
    """The step is SAFETY x the bisected limit (to 2 %) of the finer bisection
    (measured 4.2 ms: 3.3 ms)."""
    exact = stability.exact_limit(light_weak)
    assert light_weak.h_stable == pytest.approx(stability.SAFETY * exact, rel=0.02)
    assert light_weak.h_stable < stability.SAFETY * exact


def test_implicit_contact_dampers_raise_the_limit(light_weak):
    """The same body with every contact damper explicit (the former scheme): measured
    2.4 ms against 4.2 ms; the modal estimate of the explicit scheme is within 0.85-1.05
    of its exact limit (no implicit damping to couple the modes)."""
    import copy

    b = copy.deepcopy(light_weak)
    b.implicit_contacts = False
    explicit = stability.exact_limit(b)
    assert explicit < 0.7 * stability.exact_limit(light_weak)
    modal = stability.rider_limit(b)
    assert 0.85 * modal < explicit < 1.05 * modal


def _growth(body, h, duration):
    """Largest |port force| over the last quarter of ``duration`` / over the first."""
    import copy

    b = copy.deepcopy(body)
    b.h_stable, b.h_max = None, h
    b.wobble_adaptive = False  # the fixed-step scheme at h
    v = b.v.copy()
    v[b.rm.dof_v] += 1e-3  # a small kick into every joint
    b.v = v
    peaks = []
    for _ in range(int(duration / h)):
        F, _ = b.step(h, PORTS)
        peaks.append(np.abs(F).max() if np.isfinite(F).all() else np.inf)
        if not np.isfinite(peaks[-1]):
            break
    n = max(1, len(peaks) // 4)
    return max(peaks[-n:]) / max(peaks[:n])


def test_nonlinear_body_stable_inside_and_divergent_outside_the_limit(light_weak):
    exact = stability.exact_limit(light_weak)
    assert _growth(light_weak, 0.95 * exact, 1.0) < 1.5
    assert _growth(light_weak, 1.2 * exact, 1.0) > 10.0


def test_adaptive_step_bounds_the_divergence_outside_the_limit(light_weak):
    """At 1.2 x the limit the diverging wobbling masses harden and the step follows them
    (``wobble_step_limit``): the growth stays bounded (a second view of the same limit)."""
    import copy

    b = copy.deepcopy(light_weak)
    h = 1.2 * stability.exact_limit(light_weak)
    b.h_stable, b.h_max = None, h
    b.v[b.rm.dof_v] += 1e-3
    for _ in range(int(1.0 / h)):
        F, _ = b.step(h, PORTS)
    assert np.isfinite(F).all()
    assert b.state_reason(1.0) is None


def test_female_160_55_sits_10_s_at_a_10_ms_step():
    """The rider of issue 10 that blew up at 0.04 s at the former fixed 5 ms step."""
    body = _seated("female", 1.60, 55.0, 1.0)
    n = int(np.ceil(0.01 / body.h_internal_max - 1e-9))
    assert n >= 3
    for _ in range(1000):
        F, _ = body.step(0.01, PORTS)
    assert np.isfinite(F).all()
    assert -F[:, 2].sum() == pytest.approx(body.weight, rel=5e-3)


def test_strength_scales_the_impedance_not_the_posture():
    """The settled posture at strength 0.5 and 2 is the one at strength 1 (the muscle
    tone holds it); without ``hold_posture`` the elbows of the 78 kg rider sagged
    0.67 rad from the IK posture at strength 0.5 against 0.18 rad at strength 1, and the
    weak rider's arms and legs then oscillated with growing amplitude."""
    angles = {s: _seated("male", 1.78, 78.0, s).joint_angles for s in (0.5, 1.0, 2.0)}
    assert np.max(np.abs(angles[0.5] - angles[1.0])) < 0.02
    assert np.max(np.abs(angles[2.0] - angles[1.0])) < 0.02


@pytest.mark.slow
@pytest.mark.parametrize("strength", [0.5, 1.0, 2.0])
@pytest.mark.parametrize("gender,stature,mass", GRID)
def test_grid_seated_10_s(gender, stature, mass, strength):
    """Every rider of the grid seated on fixed ports for 10 s at the 10 ms step with
    the chosen internal step: the port forces carry the body weight within 0.5 %."""
    body = _seated(gender, stature, mass, strength)
    worst = 0.0
    for i in range(1000):
        F, _ = body.step(0.01, PORTS)
        if i >= 900:
            worst = max(worst, abs(-F[:, 2].sum() / body.weight - 1.0))
    assert np.isfinite(F).all()
    assert worst < 5e-3


def test_hardening_wobbler_shrinks_the_step_by_its_element_limit(light_weak):
    """``kernels.wobble_step_limit``: the linear laws' limit of the stiffest wobbler axis
    at rest; a thigh wobbler displaced by 3 x_nl and moving at 4 v_nl gives
    ``element_limit`` (the second implementation) with the incremental stiffness
    c (1 + 3 (3)^2) and explicit damping 2 d (4), below every other axis' limit."""
    import copy

    from cosim.models.rider.kernels import wobble_step_limit

    body = copy.deepcopy(light_weak)
    rm, law = body.rm, body.rm.wob_law
    body.q[rm.wob_q[:, :3]] = 0.0
    body.v[rm.wob_v] = 0.0
    args = (rm.wob_q, rm.wob_v, body._wob_coef, body._wob_exp, law.mass6)
    linear = min(stability.element_limit(m, c, 0.0, d) for m, c, d in zip(
        law.mass6.ravel(), law.c6.ravel(), law.d6.ravel(), strict=True))
    assert wobble_step_limit(body.q, body.v, *args) == pytest.approx(linear, rel=1e-12)
    k = rm.wob_segments.index("thigh_left")
    nl = load_params().nl_ref
    body.q[rm.wob_q[k, 0]] = 3.0 * nl["x_nl"]
    body.v[rm.wob_v[k, 1]] = 4.0 * nl["v_nl"]
    m, c, d = law.mass6[k, 0], law.c6[k, 0], law.d6[k, 0]
    expected = stability.element_limit(m, c * (1.0 + 3.0 * 9.0), 2.0 * d * 4.0, d)
    assert expected < linear
    assert wobble_step_limit(body.q, body.v, *args) == pytest.approx(expected, rel=1e-12)
