"""The R^1 -> R^n steer -> joint map, the placeholder arm IK and the lumbus pulse."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cosim.models.control.arm_ik import ARM_DOFS, ArmGeometry, _rot_axis, handlebar_arm_ik
from cosim.models.control.disturbance import DisturbanceParams, TrunkDisturbance
from cosim.models.control.joint_map import SteerJointMap


def smooth_ik(d: float) -> list[float]:
    return [math.sin(2 * d), 0.3 * d**3 - d, math.exp(d) - 1.0]


def test_map_reproduces_ik_at_samples_and_between():
    m = SteerJointMap.from_ik(smooth_ik, ("a_x", "b_y", "c_z"), (-0.5, 0.5), 41)
    for d in np.linspace(-0.5, 0.5, 41):  # sample points: exact
        assert m(float(d)) == pytest.approx(smooth_ik(float(d)), abs=1e-14)
    h = 1.0 / 40
    err = max(np.max(np.abs(np.subtract(m(float(d)), smooth_ik(float(d)))))
              for d in np.linspace(-0.49, 0.49, 997))
    # not-a-knot cubic spline: O(h^4) error; sin(2 d) has |f''''| <= 16
    assert err < 16 * h**4 / 10


def test_map_is_smooth_c1_and_holds_ends():
    m = SteerJointMap.from_ik(smooth_ik, ("a", "b", "c"), (-0.5, 0.5), 21)
    knots = np.linspace(-0.5, 0.5, 21)[1:-1]
    for d in knots:  # derivative continuous across knots
        left = m.derivative(float(d) - 1e-9)
        right = m.derivative(float(d) + 1e-9)
        assert left == pytest.approx(right, abs=1e-6)
        assert m.derivative(float(d)) == pytest.approx(
            [2 * math.cos(2 * d), 0.9 * d**2 - 1, math.exp(d)], abs=2e-3)
    assert m(0.9) == pytest.approx(smooth_ik(0.5))
    assert m(-0.9) == pytest.approx(smooth_ik(-0.5))


def test_map_rejects_wrong_joint_count_and_bad_ik():
    with pytest.raises(ValueError, match="IK returned 3 joint values for 2 names"):
        SteerJointMap.from_ik(smooth_ik, ("a", "b"))
    with pytest.raises(ValueError, match="IK gave non-finite joint values"):
        SteerJointMap.from_ik(lambda d: [math.nan if d > 0.3 else 0.0], ("a",))
    with pytest.raises(ValueError, match="steer command is NaN"):
        SteerJointMap.from_ik(smooth_ik, ("a", "b", "c"))(math.nan)


def fk_grip(q_shoulder: tuple[float, float, float], q_elbow: float, shoulder: np.ndarray,
            geom: ArmGeometry) -> np.ndarray:
    """Forward kinematics of the placeholder arm: shoulder rotation vector (Rodrigues),
    elbow about the upper arm's y; the arm hangs along -z in the reference posture."""
    rv = np.asarray(q_shoulder)
    R = _rot_axis(rv, float(np.linalg.norm(rv))) if np.linalg.norm(rv) > 0 else np.eye(3)
    elbow = shoulder + R @ np.array([0, 0, -geom.l_upper])
    Re = R @ _rot_axis(np.array([0, 1.0, 0]), q_elbow)
    return elbow + Re @ np.array([0, 0, -geom.l_fore])


@pytest.mark.parametrize("steer", [-0.4, -0.1, 0.0, 0.15, 0.4])
def test_placeholder_ik_puts_the_hands_on_the_turned_grips(steer):
    geom = ArmGeometry()
    q = handlebar_arm_ik(geom)(steer)
    assert len(q) == len(ARM_DOFS)
    axis = np.array([-math.sin(geom.rake), 0.0, math.cos(geom.rake)])
    R = _rot_axis(axis, steer)
    head = np.array(geom.head)
    for side, off in (("left", 0), ("right", 7)):
        m = np.array([1.0, 1.0 if side == "left" else -1.0, 1.0])
        grip = head + R @ (np.array(geom.grip_offset) * m)
        hand = fk_grip(tuple(q[off:off + 3]), q[off + 3], np.array(geom.shoulder) * m, geom)
        assert np.linalg.norm(hand - grip) < 1e-9
        assert q[off + 4:off + 7] == [0.0, 0.0, 0.0]  # forearm rotation, wrist held


def test_placeholder_ik_is_mirror_symmetric():
    ik = handlebar_arm_ik()
    a, b = ik(0.2), ik(-0.2)
    # left arm at +steer mirrors the right arm at -steer: the rotation vector's x and z
    # change sign (a reflection in y maps an axial vector (x, y, z) to (-x, y, -z))
    assert a[0:4] == pytest.approx([-b[7], b[8], -b[9], b[10]], abs=1e-12)


@pytest.mark.parametrize("shape,expect", [("rect", 1.0), ("half_sine", 1.0),
                                          ("haversine", 1.0), ("sine", 0.0)])
def test_lumbus_pulse_shapes(shape, expect):
    dist = TrunkDisturbance(DisturbanceParams(start=2.0, duration=0.4,
                                              amplitude=(0.0, 0.0, 50.0), shape=shape))
    assert dist.torque(1.99) == (0.0, 0.0, 0.0)
    assert dist.torque(2.2)[2] == pytest.approx(50.0 * expect, abs=1e-9)
    assert dist.torque(2.401) == (0.0, 0.0, 0.0)
    # impulse: rect 20, half-sine 2/pi * 20, haversine 10, sine 0 (N m s)
    t = np.linspace(1.5, 3.0, 150001)
    imp = np.trapezoid([dist.torque(float(x))[2] for x in t], t)
    want = {"rect": 20.0, "half_sine": 40 / math.pi, "haversine": 10.0, "sine": 0.0}[shape]
    assert imp == pytest.approx(want, abs=2e-3)


def test_disturbance_params_validate():
    with pytest.raises(ValueError, match="disturbance shape must be one of"):
        DisturbanceParams(shape="square")


def test_map_extrapolates_along_the_end_tangents():
    m = SteerJointMap.from_ik(smooth_ik, ("a", "b", "c"), (-0.2, 0.2), 21, extrapolate=True)
    for end in (-0.2, 0.2):
        slope = m.derivative(end + math.copysign(0.01, end))  # the end tangent
        inside = m.derivative(end - math.copysign(1e-9, end))
        assert inside == pytest.approx(slope, abs=1e-7)  # C1 across the end
        for beyond in (0.05, 0.3):
            d = end + math.copysign(beyond, end)
            want = np.add(m(end), np.multiply(slope, d - end))
            assert m(d) == pytest.approx(want.tolist(), abs=1e-12)
            assert m.derivative(d) == pytest.approx(slope, abs=1e-12)
    # continuous (C1) at the ends, and the tangents are the IK's to the spline's accuracy
    assert m(0.2 + 1e-9) == pytest.approx(m(0.2 - 1e-9), abs=1e-8)
    assert m.derivative(0.2) == pytest.approx([2 * math.cos(0.4), 0.9 * 0.04 - 1,
                                               math.exp(0.2)], abs=2e-3)


def test_into_writes_the_call_values_into_a_view_only():
    """``into`` writes exactly the values of ``__call__`` into a slice of a larger array,
    inside the range, at and beyond its ends, and leaves the rest of it alone."""
    m = SteerJointMap.from_ik(smooth_ik, ("a", "b", "c"), (-0.2, 0.2), 21, extrapolate=True)
    for steer in (-0.35, -0.2, -0.137, 0.0, 0.05, 0.2, 0.41):
        buf = np.full(7, -7.0)
        m.into(steer, buf[2:5])
        assert buf[2:5].tolist() == m(steer)
        assert buf[[0, 1, 5, 6]].tolist() == [-7.0] * 4
    with pytest.raises(ValueError, match="steer command is NaN"):
        m.into(math.nan, np.zeros(3))


def test_rider_arm_ik_skeleton_places_the_body_as_the_full_rider():
    """The arm map's rider has no wobbling masses (a small Pinocchio data): placed on the
    motorcycle it takes the full body's skeleton configuration, and its turned-bars IK
    the same arm angles (the wobblers' joints follow the skeleton, carry nothing the IK
    reads)."""
    from cosim.models.control.rider_arm_ik import motorcycle_ports
    from cosim.models.rider.body import PortKinematics, RiderBody, angles_from_q
    from cosim.models.rider.init import _dls, place_in_posture
    from cosim.models.rider.params import load_params, without_wobbling_masses

    ports = motorcycle_ports()
    bodies = [RiderBody("female", 1.52, 50.0, params=p)
              for p in (load_params(), without_wobbling_masses(load_params()))]
    assert bodies[1].model.nv == 41 < bodies[0].model.nv
    assert bodies[1].weight == pytest.approx(bodies[0].weight, rel=1e-12)
    angles = []
    for body in bodies:
        p = ports(0.0)
        place_in_posture(body, PortKinematics(p[:, 0:3], p[:, 3:7], p[:, 7:10], p[:, 10:13]))
        rm = body.rm
        grips = ports(0.1)[1:3, 0:3]
        hands = (rm.seg_joint["hand_left"], rm.seg_joint["hand_right"])
        q, err = _dls(body, body.q.copy(), [(hands[k], rm.hand_point[k], grips[k])
                                            for k in range(2)], list(ARM_DOFS),
                      np.ones(len(ARM_DOFS)))  # fmt: skip
        assert err < 1e-5
        angles.append(angles_from_q(rm, q))
    np.testing.assert_array_equal(angles[1], angles[0])
