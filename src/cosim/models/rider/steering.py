"""Steering by torque (the paper's actuator mode "torque/force by motorcycle rider
controller"): a steering torque about the motorcycle's steering axis realised as the
arm joint torques that push the grips with a force couple.

The couple: forces F at the left grip and -F at the right, F = c (a x d) / 2 with a the
steering axis (unit, world), d the left-minus-right grip vector; its moment d x F has
the component c (|d|^2 - (a . d)^2) / 2 along a, so c = 2 T / |d_perp|^2 gives the
torque T (N m, positive about +a: turning left). Each arm holds its grip force by the
statics of its own chain, tau = J^T F (J the hand grip point's linear Jacobian, world
axes, Pinocchio's generalised velocities: child-frame rates of the spherical
shoulders), restricted to that arm's shoulder, elbow and wrist DOFs: muscle torques
between the segments, so no external force acts on the body. The couple's reaction
reaches the thorax through the shoulders. Not scaled by strength (the
rider's impedance is).

The steering axis in the grip port frames (the steering assembly's axes: x forward,
z up at zero steer) is (-sin caster, 0, cos caster).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin


def steer_axis_local(caster: float) -> np.ndarray:
    """(3,) unit steering axis in the grip port frames for a caster angle (rad)."""
    return np.array([-math.sin(caster), 0.0, math.cos(caster)])


def couple_forces(torque: float, axis: np.ndarray, r_left: np.ndarray, r_right: np.ndarray
                  ) -> np.ndarray:  # fmt: skip
    """(3,) N, the force on the left grip (-that on the right) of the couple with
    moment ``torque`` (N m) about ``axis`` (unit, world); grip points r (m, world)."""
    d = r_left - r_right if isinstance(r_left, np.ndarray) else (
        np.asarray(r_left, float) - np.asarray(r_right, float))
    d_perp2 = float(d @ d - (axis @ d) ** 2)
    if d_perp2 <= 1e-12:
        return np.zeros(3)
    # axis x d in floats: the products and differences of np.cross (the same bits),
    # without its array overhead (it is called at every step of the ride)
    (a0, a1, a2), (d0, d1, d2) = axis.tolist(), d.tolist()
    c = np.array([a1 * d2 - a2 * d1, a2 * d0 - a0 * d2, a0 * d1 - a1 * d0])
    return (torque / d_perp2) * c


def arm_torques(body, torque: float, axis: np.ndarray) -> np.ndarray:
    """(35,) N m in ``rm.dof_names`` order: the arm DOFs' torques that push the grips
    with the couple of ``torque`` (N m) about ``axis`` (unit, world), at the body's
    configuration; zero elsewhere."""
    rm, m, d = body.rm, body.model, body.data
    pin.computeJointJacobians(m, d, body.q)
    out = np.zeros(len(rm.dof_names))
    pts = []
    jacs = []
    for k, side in enumerate(("left", "right")):
        j = rm.seg_joint[f"hand_{side}"]
        J = pin.getJointJacobian(m, d, j, pin.LOCAL_WORLD_ALIGNED)
        M = d.oMi[j]
        r = M.rotation @ rm.hand_point[k]
        r0, r1, r2 = r.tolist()
        S = np.array([[0.0, -r2, r1], [r2, 0.0, -r0], [-r1, r0, 0.0]])
        jacs.append(J[:3] - S @ J[3:])
        pts.append(M.translation + r)
    F = couple_forces(torque, axis, pts[0], pts[1])
    g = jacs[0].T @ F - jacs[1].T @ F
    for side in ("left", "right"):
        idx = body.arm_dofs[side]
        out[idx] = g[rm.dof_v[idx]]
    return out
