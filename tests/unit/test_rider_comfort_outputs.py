"""Ride-comfort outputs of the rider body against closed forms: at rest, and under a
prescribed rigid motion of the whole body."""

from __future__ import annotations

import copy

import numpy as np
import pinocchio as pin
import pytest

from cosim.models.rider.body import PortKinematics, RiderBody
from cosim.models.rider.comfort import neck_load, seat_pelvis_acceleration
from cosim.models.rider.init import initialise

G = 9.81


@pytest.fixture(scope="module")
def seated() -> tuple[RiderBody, PortKinematics]:
    body = RiderBody("male", 1.741, 73.0)
    ports = PortKinematics.at_rest(body.params.ports)
    initialise(body, ports)
    for _ in range(500):
        body.step(1e-3, ports)
    return body, ports


def _head_neck(body: RiderBody) -> tuple[float, np.ndarray]:
    """Mass (kg) and CoM (m, world) of neck + head from the anthropometry's segments."""
    d = body.model.createData()
    pin.forwardKinematics(body.model, d, body.q)
    segs = body.rm.anthro.segments
    mass = segs["neck"].mass + segs["head"].mass
    com = sum(segs[s].mass * d.oMi[body.rm.seg_joint[s]].act(np.asarray(segs[s].com, float))
              for s in ("neck", "head")) / mass
    return mass, com


def test_at_rest_pelvis_still_seat_carries_weight_neck_carries_head(seated) -> None:
    body, ports = seated
    F, _ = body.step(1e-3, ports)
    assert abs(F.sum(axis=0)[2] + body.weight) < 0.005 * body.weight
    a = seat_pelvis_acceleration(body)
    assert np.abs(a[:3]).max() < 0.05 and np.abs(a[3:]).max() < 0.5
    mass, com = _head_neck(body)
    W = neck_load(body)
    R = body.data.oMi[body.rm.seg_joint["neck"]].rotation
    o = body.data.oMi[body.rm.seg_joint["neck"]].translation
    F_world, T_world = R @ W[:3], R @ W[3:]
    weight = np.array([0.0, 0.0, mass * G])
    assert np.linalg.norm(F_world - weight) < 0.005 * mass * G
    # the joint torque balances the moment of the weight about the joint centre
    T_ref = np.cross(com - o, weight)
    assert np.linalg.norm(T_world - T_ref) < 0.02 * np.linalg.norm(T_ref) + 0.02


def _prescribed(body: RiderBody, a_lin_pelvis: np.ndarray, alpha_pelvis: np.ndarray,
                saddle_q: np.ndarray) -> RiderBody:
    """A copy at rest with only the free flyer accelerating (pelvis frame components)."""
    b = copy.deepcopy(body)
    b.v = np.zeros(b.model.nv)
    b.a = np.zeros(b.model.nv)
    b.a[0:3], b.a[3:6] = a_lin_pelvis, alpha_pelvis
    b._ports[0, 3:7] = saddle_q
    return b


def test_rigid_translation_in_a_tilted_seat_frame(seated) -> None:
    body, _ = seated
    R_p = pin.Quaternion(body.q[6], *body.q[3:6]).matrix()  # pelvis -> world
    a_world = np.array([1.5, -0.7, 3.0])
    yaw, pitch = 0.5, -0.2
    R_s = pin.rpy.rpyToMatrix(0.0, pitch, yaw)  # saddle -> world
    qs = pin.Quaternion(R_s)
    b = _prescribed(body, R_p.T @ a_world, np.zeros(3), [qs.w, qs.x, qs.y, qs.z])
    a = seat_pelvis_acceleration(b)
    np.testing.assert_allclose(a[:3], R_s.T @ a_world, atol=1e-10)
    np.testing.assert_allclose(a[3:], 0.0, atol=1e-10)
    # every point of the rigid body accelerates with a_world: neck force m (a - g)
    mass = sum(body.rm.anthro.segments[s].mass for s in ("neck", "head"))
    R_n = b.data.oMi[b.rm.seg_joint["neck"]].rotation
    F = R_n @ neck_load(b)[:3]
    np.testing.assert_allclose(F, mass * (a_world + [0.0, 0.0, G]), rtol=1e-9, atol=1e-9)


def test_rigid_rotation_about_the_pelvis(seated) -> None:
    body, _ = seated
    R_p = pin.Quaternion(body.q[6], *body.q[3:6]).matrix()
    alpha = np.array([2.0, -1.0, 0.5])  # rad/s^2, world
    b = _prescribed(body, np.zeros(3), R_p.T @ alpha, [1.0, 0.0, 0.0, 0.0])
    a = seat_pelvis_acceleration(b)
    np.testing.assert_allclose(a[3:], alpha, atol=1e-10)
    # the contact point: seat sphere centre - radius z, at rest v = 0: a = alpha x r
    oM = b.data.oMi[b.rm.seg_joint["pelvis"]]
    contact = oM.act(np.asarray(b.rm.seat_centre, float)) - [0.0, 0.0, b.seat.radius]
    np.testing.assert_allclose(a[:3], np.cross(alpha, contact - oM.translation), atol=1e-10)


def _adapter(**params: float):
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "fmus" / "rider_body.py"
    spec = importlib.util.spec_from_file_location("rider_body_fmu", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    inst = mod.RiderBody(instance_name="r", resources="", visible=False)
    vr = {v.name: v.value_reference for v in inst.vars.values()}
    if params:
        inst.set_real([vr[k] for k in params], list(params.values()))
    inst.enter_initialization_mode()
    inst.exit_initialization_mode()
    for i in range(300):
        inst.do_step(i * 1e-3, 1e-3)
    return inst, vr


def test_adapter_rows_and_seat_parameters() -> None:
    """The new output rows read the model's values; seat_C_z reaches the seat law: the
    static penetration under the same load halves when the stiffness doubles."""
    inst, vr = _adapter()
    stiff, vr2 = _adapter(seat_C_z=100000.0)
    names = [f"seat_pelvis.a_{a}" for a in ("x", "y", "z", "rx", "ry", "rz")]
    names += [f"neck.{c}_{a}" for c in "FT" for a in "xyz"]
    y = np.array(inst.get_real([vr[n] for n in names]))
    # the adapter's compiled kernel (kernels.body_outputs) against the Pinocchio frame
    # accelerations: equal to rounding of the largest component
    ref = seat_pelvis_acceleration(inst._body)
    np.testing.assert_allclose(y[:6], ref, rtol=0, atol=1e-13 * np.abs(ref).max())
    np.testing.assert_allclose(y[6:], neck_load(inst._body), rtol=1e-12)
    segs = inst._body.rm.anthro.segments
    assert np.linalg.norm(y[6:9]) == pytest.approx((segs["neck"].mass + segs["head"].mass) * G,
                                                   rel=0.005)
    assert np.abs(y[:3]).max() < 0.1
    pen = inst.get_real([vr["seat.penetration"], vr["saddle.F_z"]])
    pen2 = stiff.get_real([vr2["seat.penetration"], vr2["saddle.F_z"]])
    assert pen2[0] / pen[0] == pytest.approx(0.5 * pen2[1] / pen[1], rel=0.01)
