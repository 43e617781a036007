"""Steering by torque (issue 10 item 2): the grip force couple and the arm torques that
apply it (``cosim.models.rider.steering``), and the controller's torque mode.

References: the couple's moment from the cross product (closed form); the arm
torques against the virtual work of the grip forces on hand velocities obtained by
finite differences of the hand positions (a second way to the Jacobian); the steer
servo's torque from its two gains by hand."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from cosim.models.control.pid import PIDGains
from cosim.models.control.rider import RiderControl, RiderControlParams
from cosim.models.rider.body import PortKinematics, RiderBody
from cosim.models.rider.init import initialise
from cosim.models.rider.params import load_params
from cosim.models.rider.steering import (
    arm_torques,
    couple_forces,
    felt_torque,
    steer_axis_local,
)

PORTS = PortKinematics.at_rest(load_params().ports)
CASTER = 0.4538


def test_couple_has_the_torque_about_the_axis_and_no_net_force():
    a = steer_axis_local(CASTER)
    r_l, r_r = np.array([0.9, 0.33, 1.05]), np.array([0.92, -0.35, 1.02])
    F = couple_forces(12.5, a, r_l, r_r)
    M = np.cross(r_l, F) + np.cross(r_r, -F)  # any reference point: a couple
    assert M @ a == pytest.approx(12.5, rel=1e-12)
    assert F @ a == pytest.approx(0.0, abs=1e-12)
    assert np.linalg.norm(steer_axis_local(CASTER)) == pytest.approx(1.0)
    assert steer_axis_local(CASTER)[0] == pytest.approx(-math.sin(CASTER))


@pytest.fixture(scope="module")
def seated():
    body = RiderBody("male", 1.78, 78.0, 1.0, h_max=0.01)
    initialise(body, PORTS)
    return body


def test_step_arm_torques_are_the_arm_torques(seated):
    """The step's compiled couple (``data.steer_bias``: ``kernels.arm_couple_torques``
    from Pinocchio's world-frame joint Jacobians) equals ``arm_torques`` (the point
    Jacobians of the hands), on bars turned and moved off the rest ports."""
    import copy

    from cosim.models.rider.data import steer_bias

    body = copy.deepcopy(seated)
    turn = pin.Quaternion(pin.exp3(np.array([0.05, -0.1, 0.3])))
    body._ports[1, 3:7] = [turn.w, turn.x, turn.y, turn.z]
    body.q = pin.integrate(body.model, body.q, 0.02 * np.random.default_rng(5).normal(
        size=body.model.nv))
    body.steer_torque = 13.0
    body.act.bias[:] = 0.0
    steer_bias(body.rm, body.rider_data)
    ref = arm_torques(body, 13.0, body._steer_axis_world)
    arm = body.rm.arm_all
    assert np.abs(ref[arm]).max() > 1.0
    np.testing.assert_allclose(body.act.bias[arm], ref[arm], rtol=0,
                               atol=1e-12 * np.abs(ref).max())  # fmt: skip
    assert not np.delete(body.act.bias, arm).any()


def test_arm_torques_do_the_grip_forces_virtual_work(seated):
    """tau . v = F . v_hand_left - F . v_hand_right for any arm motion v (v-space),
    the hand velocities by finite differences of the hand positions."""
    body = seated
    a = steer_axis_local(CASTER)
    tau = arm_torques(body, 10.0, a)
    rm, m, d = body.rm, body.model, body.data
    assert np.count_nonzero(tau) == 14  # the arm DOFs only
    arm = np.concatenate([body.arm_dofs["left"], body.arm_dofs["right"]])
    assert set(np.flatnonzero(tau)) == set(arm)

    def hands(q):
        pin.forwardKinematics(m, d, q)
        out = []
        for k, side in enumerate(("left", "right")):
            M = d.oMi[rm.seg_joint[f"hand_{side}"]]
            out.append(M.translation + M.rotation @ rm.hand_point[k])
        return out

    pin.computeJointJacobians(m, d, body.q)
    pl, pr = hands(body.q)
    F = couple_forces(10.0, a, pl, pr)
    rng = np.random.default_rng(3)
    for _ in range(3):
        v = np.zeros(m.nv)
        v[rm.dof_v[arm]] = rng.normal(size=arm.size)
        eps = 1e-7
        ql, qr = hands(pin.integrate(m, body.q, eps * v))
        power_forces = F @ (ql - pl) / eps - F @ (qr - pr) / eps
        power_torques = tau @ v[rm.dof_v]
        assert power_torques == pytest.approx(power_forces, rel=1e-5)


@pytest.mark.parametrize("integral_time", [0.5, 1e3])
def test_rider_pushes_the_grips_with_the_couple(integral_time):
    """On fixed ports, 1 s after a 10 N m steering torque, the felt torque (the moment
    of the rider's added grip wrenches about the axis through the grips' midpoint) is
    60-80 % of the command: the couple's reaction turns the trunk and the arm posture
    impedance about the held set values pushes back (measured 7.0 N m with the PIDs'
    integrators, T_i 0.5 s, 7.2 N m with the arms as a PD impedance, T_i 1e3 s, as in
    the torque-steered rides: within the second the integrators take little more)."""
    import dataclasses

    params = dataclasses.replace(load_params(), integral_time=integral_time)
    body = RiderBody("male", 1.78, 78.0, 1.0, params=params, h_max=0.01)
    initialise(body, PORTS)
    for _ in range(50):
        body.step(0.01, PORTS)
    W0 = body.port_W.copy()
    body.steer_torque = 10.0
    for _ in range(100):
        body.step(0.01, PORTS)
    felt = felt_torque(PORTS.r[1:3], body.port_W[1:3] - W0[1:3], steer_axis_local(CASTER))
    assert 0.6 * 10.0 < felt < 0.8 * 10.0
    assert body.steer_felt == pytest.approx(
        felt_torque(PORTS.r[1:3], body.port_W[1:3], steer_axis_local(CASTER)))


def test_felt_torque_of_a_couple_is_its_torque_and_a_net_force_adds_its_moment():
    """A couple (``couple_forces``, a second construction) is felt as its torque; grip
    torques add their component along the axis; equal forces on both grips have no
    moment about their midpoint."""
    a = steer_axis_local(CASTER)
    grips = np.array([[0.9, 0.33, 1.05], [0.92, -0.35, 1.02]])
    F = couple_forces(-7.5, a, grips[0], grips[1])
    W = np.zeros((2, 6))
    W[0, :3], W[1, :3] = F, -F
    assert felt_torque(grips, W, a) == pytest.approx(-7.5, rel=1e-12)
    W[:, 3:] = [[0.0, 0.0, 1.5], [0.0, 0.0, 0.5]]  # grip torques about z add a_z x 2 N m
    assert felt_torque(grips, W, a) == pytest.approx(-7.5 + 2.0 * a[2], rel=1e-12)
    W[:] = 0.0
    W[:, 1] = 40.0  # the same lateral force on both grips: no moment about their midpoint
    assert felt_torque(grips, W, a) == pytest.approx(0.0, abs=1e-12)


def test_controller_torque_mode_is_the_steer_servo_as_a_torque():
    p = RiderControlParams(steer_mode="torque", steer_torque_max=60.0,
                           steer=PIDGains(kp=300.0, kd=20.0, u_min=-60.0, u_max=60.0))
    ctl = RiderControl(p)
    kw = dict(speed=15.0, target_speed=15.0, roll=0.05, roll_rate=0.1, lateral_error=0.0,
              heading_error=0.0, curvature=0.0, steer=0.01, steer_rate=0.2)
    cmd = ctl.step(0.01, **kw)
    assert cmd.steer_command == 0.01  # the measured steer: the posture followed
    assert cmd.steer_torque == pytest.approx(300.0 * (cmd.steer_desired - 0.01) - 20.0 * 0.2)
    big = RiderControl(p).step(0.01, **{**kw, "roll": 0.5})
    assert big.steer_torque == -60.0  # clipped
    with pytest.raises(ValueError, match="steer_mode must be 'angle' or 'torque', got 'x'"):
        RiderControl(RiderControlParams(steer_mode="x"))


def test_a_non_finite_state_is_named_by_its_joint(seated):
    """``state_reason``: None while finite; a NaN in the right ankle's angle rate or in a
    wobbling mass's position names that Pinocchio joint (by its q / v index range)."""
    import copy

    body = copy.deepcopy(seated)
    assert body.state_reason(1.0) is None
    m = body.model
    j = m.getJointId("ankle_right")
    body.v[m.idx_vs[j]] = math.nan
    assert body.state_reason(2.5) == (f"state not finite at t = 2.500 s (first: "
                                      f"v[{m.idx_vs[j]}], joint ankle_right)")
    body.v[m.idx_vs[j]] = 0.0
    w = m.getJointId("wobble_thorax")
    body.q[m.idx_qs[w] + 2] = math.inf
    assert "joint wobble_thorax" in body.state_reason(3.0)
    body.q[m.idx_qs[w] + 2] = 0.0
    body.v[m.idx_vs[j]] = -2.0e3  # finite but diverging
    assert body.state_reason(4.0) == (f"state diverging at t = 4.000 s (v[{m.idx_vs[j]}] = "
                                      f"-2e+03, joint ankle_right)")
