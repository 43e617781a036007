"""The rider's Model/Data split: one constant model, several independent datas, and the
linearisation about a seated equilibrium on it (as for the motorcycle)."""

from __future__ import annotations

import copy

import numpy as np
import pinocchio as pin
import pytest

from cosim.models.mbs.blas import one_thread
from cosim.models.rider import linear
from cosim.models.rider.body import PortKinematics, RiderBody
from cosim.models.rider.init import initialise, place_in_posture
from cosim.models.rider.model import rider_model
from cosim.models.rider.stability import linearised_laws

DT = 0.01


def _ports(rest: PortKinematics, t: float, phase: float) -> PortKinematics:
    """The rest ports heaving 2 mm at 3 Hz (position and velocity consistent)."""
    w = 2.0 * np.pi * 3.0
    dz = np.array([0.0, 0.0, 2e-3 * np.sin(w * t + phase)])
    dv = np.array([0.0, 0.0, 2e-3 * w * np.cos(w * t + phase)])
    return PortKinematics(rest.r + dz, rest.q, rest.v + dv, rest.w)


def _placed(body: RiderBody, rest: PortKinematics, h_stable: float | None) -> RiderBody:
    place_in_posture(body, rest)  # IK only: no settling needed for the comparison
    body.h_stable = h_stable
    return body


def _ride(bodies: list[RiderBody], rest: PortKinematics, steps: int,
          first: int = 0) -> list[np.ndarray]:
    """Step the bodies in turn (interleaved), body k (counted from ``first``) on its own
    port motion and steering torque; returns each body's port wrenches per step."""
    out = [[] for _ in bodies]
    for i in range(steps):
        for k, b in enumerate(bodies, start=first):
            b.steer_torque = (3.0 + k) * np.sin(2.0 * np.pi * i * DT)
            b.step(DT, _ports(rest, i * DT, phase=k))
            out[k - first].append(b.port_W.copy())
    return [np.array(w) for w in out]


def test_two_datas_of_one_model_step_as_two_separate_bodies_bitwise() -> None:
    """Two datas of one model at different strengths (so different armatures h D in the
    shared Pinocchio model, reloaded at each switch) and internal steps, stepped
    interleaved, give bit for bit the results of two bodies with models of their own
    stepped one after the other."""
    rm = rider_model("female", 1.63, 62.0)
    rest = PortKinematics.at_rest(rm.params.ports)
    shared = [_placed(RiderBody.of(rm, strength=1.0, h_max=DT), rest, 2.5e-3),
              _placed(RiderBody.of(rm, strength=0.5, h_max=DT), rest, 1.9e-3)]
    assert shared[0].rm is shared[1].rm and shared[0].rider_data is not shared[1].rider_data
    alone = [_placed(RiderBody("female", 1.63, 62.0, 1.0, h_max=DT), rest, 2.5e-3),
             _placed(RiderBody("female", 1.63, 62.0, 0.5, h_max=DT), rest, 1.9e-3)]
    assert alone[0].rm is not alone[1].rm
    together = _ride(shared, rest, 40)
    separate = [_ride([alone[0]], rest, 40)[0], _ride([alone[1]], rest, 40, first=1)[0]]
    for k in range(2):
        assert np.isfinite(together[k]).all() and np.abs(together[k]).max() > 10.0
        assert np.array_equal(together[k], separate[k])
        assert np.array_equal(shared[k].q, alone[k].q)
        assert np.array_equal(shared[k].act.integ, alone[k].act.integ)
    assert not np.array_equal(together[0], together[1])  # they did ride differently


def test_model_step_is_the_bodys_step_and_a_data_copy_is_independent() -> None:
    rm = rider_model()
    rest = PortKinematics.at_rest(rm.params.ports)
    body = _placed(RiderBody.of(rm, h_max=DT), rest, 3e-3)
    d2 = copy.deepcopy(body.rider_data)
    F, T = rm.step(d2, DT, _ports(rest, 0.0, 0.0))
    body.step(DT, _ports(rest, 0.0, 0.0))
    assert np.array_equal(F, body.port_F) and np.array_equal(T, body.port_T)
    assert np.array_equal(d2.q, body.q)
    d2.q = pin.neutral(rm.model)  # its own state: the body's stays
    assert not np.array_equal(d2.q, body.q)


@pytest.fixture(scope="module")
def seated():
    """The reference rider settled on ports at rest, and its state matrix."""
    rm = rider_model("male", 1.78, 78.0)
    d = rm.create_data(1.0, DT)
    initialise(RiderBody.of(rm, d), PortKinematics.at_rest(rm.params.ports))
    return rm, d, linear.jacobian(rm, d)


def test_linearisation_about_the_seated_equilibrium(seated) -> None:
    """At the settled state the continuous model's acceleration vanishes (equilibrium),
    the state matrix has the kinematic block [0 I], and every mode decays (a rider on
    fixed ports at rest is asymptotically stable: the contacts hold every rigid-body
    motion)."""
    rm, d, A = seated
    nv = rm.nv
    a0 = linear.state_derivative(rm, d, d.q, np.zeros(2 * nv))[nv:]
    assert np.abs(a0).max() < 1e-5
    np.testing.assert_array_equal(A[:nv, :nv], 0.0)
    np.testing.assert_allclose(A[:nv, nv:], np.eye(nv), atol=1e-9)
    with one_thread():
        assert np.linalg.eigvals(A).real.max() < 0.0


def test_linearised_seat_bounce_against_independent_answers(seated) -> None:
    """The mode that is mostly the pelvis bouncing on the seat: its natural frequency
    from the finite-difference state matrix of the stepping code against (a) the modal
    model of ``stability.linearised_laws`` (the contact laws linearised analytically
    through the contact Jacobians: another linearisation of the same laws, which
    leaves out the geometric stiffness of gravity and the preloads, and takes the
    seat damper two-sided), (b) the one-mass estimate sqrt(C_z / m_s) with the seat
    carrying m_s = 75 % of the body (init.py's static seat load) and (c) the 4-6 Hz of
    seated people on rigid seats (the range test_rider_vibration holds the simulated
    transmissibility peak to)."""
    rm, d, A = seated
    nv = rm.nv
    fd = linear.modes(A)
    share = linear.pelvis_vertical_share(rm, d, fd.shape)
    k = int(np.argmax(share))
    f_fd = fd.frequency[k]
    assert share[k] > 0.6  # a clear bounce mode
    M, K, Ce, Ci = linearised_laws(RiderBody.of(rm, d))
    Ms = np.linalg.solve(M, np.hstack((K, Ce + Ci)))
    Aa = np.block([[np.zeros((nv, nv)), np.eye(nv)], [-Ms[:, :nv], -Ms[:, nv:]]])
    an = linear.modes(Aa)
    ka = int(np.argmax(linear.pelvis_vertical_share(rm, d, an.shape)))
    one_mass = np.sqrt(rm.params.seat.C_z / (0.75 * rm.mass)) / (2.0 * np.pi)
    assert f_fd == pytest.approx(an.frequency[ka], rel=0.1)
    assert f_fd == pytest.approx(one_mass, rel=0.05)
    assert 4.0 <= f_fd <= 6.0
