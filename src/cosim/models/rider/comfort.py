"""Ride-comfort outputs of the rider body: seat-pelvis accelerations and the neck load.

Read from a :class:`cosim.models.rider.body.RiderBody` after a step (its q, v and the
last acceleration a; nothing of its state is changed apart from Pinocchio's ``data``,
which the next step recomputes from scratch).

* ``seat_pelvis_acceleration``: the inertial acceleration of the pelvis at the seat
  interface, in the ISO 2631-1 basicentric axes of the seat: x forward, y left, z up of
  the ``saddle`` port frame (z the seat surface normal). Translational: the pelvis
  material point at the seat contact (the seat sphere's point nearest the saddle plane,
  centre - radius n); rotational: the pelvis's angular acceleration (rx roll about x, ry
  pitch about y, rz yaw about z). Kinematic: gravity is not included, a body at rest
  reads 0 (an accelerometer on the seat pad reads this plus the 1 g of gravity, which
  the weightings' 0.4 Hz high pass removes from z).
* ``neck_load``: the wrench the thorax applies to the neck and head through the neck
  joint (thorax/neck, C7-T1 level), force and torque about the joint centre, in the neck
  joint frame (the neck segment's frame: x forward, y left, z up along the neck in the
  reference posture). Newton-Euler over the neck-head subtree, wobbling masses included
  (Pinocchio's RNEA ``data.f``); at rest its force is the weight of head and neck,
  upwards.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

_RF = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def saddle_rotation(body) -> np.ndarray:
    """(3, 3) saddle port frame -> world, from the body's last port input."""
    w, x, y, z = body._ports[0, 3:7] / np.linalg.norm(body._ports[0, 3:7])
    return pin.Quaternion(w, x, y, z).matrix()


def seat_pelvis_acceleration(body, kinematics_current: bool = False) -> np.ndarray:
    """(6,) [a_x, a_y, a_z (m/s^2), a_rx, a_ry, a_rz (rad/s^2)] of the pelvis at the seat
    contact, saddle frame axes (ISO 2631-1 basicentric: x forward, y left, z up).
    ``kinematics_current``: the Pinocchio data already holds the second-order forward
    kinematics of (q, v, a) (e.g. for the body outputs of the same step)."""
    m, d = body.model, body.data
    if not kinematics_current:
        pin.forwardKinematics(m, d, body.q, body.v, body.a)
    jp = body.rm.seg_joint["pelvis"]
    R_s = saddle_rotation(body)
    oM = d.oMi[jp]
    centre = np.asarray(body.rm.seat_centre, float)
    contact = centre - oM.rotation.T @ (body.seat.radius * R_s[:, 2])  # pelvis frame
    place = pin.SE3(np.eye(3), contact)
    lin = pin.getFrameClassicalAcceleration(m, d, jp, place, _RF).linear
    ang = pin.getFrameAcceleration(m, d, jp, place, _RF).angular
    return np.concatenate((R_s.T @ lin, R_s.T @ ang))


def neck_load(body) -> np.ndarray:
    """(6,) [F_x, F_y, F_z (N), T_x, T_y, T_z (N m)]: wrench of the thorax on neck + head
    through the neck joint, about the joint centre, neck joint frame axes."""
    m, d = body.model, body.data
    pin.rnea(m, d, body.q, body.v, body.a)
    return d.f[body.rm.seg_joint["neck"]].vector.copy()
