"""The rider body: state, one time step, port forces, outputs.

``RiderBody`` holds the mutable state of one rider (Pinocchio data, q, v, actuator
integrators, contact anchors) over an immutable ``model.RiderModel``. It is driven by the
kinematics of the five motorcycle ports (docs/interfaces.md, world frame ISO 8855) and
returns the force and torque the rider applies to the motorcycle at each port.

Integration: semi-implicit (symplectic) Euler on the Lie group, v+ = v + h a, q+ = q (+)
h v+ (Pinocchio's ``integrate``, compiled: ``kernels.euler_advance``), with h <=
``h_max`` (1 ms default), and the linear joint and wobbling-mass dampers
taken implicitly: (M + h D) (v+ - v) = h (f - D v), which is ABA with an armature h D on
those DOFs (D diagonal in joint coordinates), so it costs nothing. Without it the trunk
dampers of table 4 (lumbus 35, thorax 25 Nms/rad) on the abdomen's rigid part
(I ~ 0.03 kg m^2) give D h / I > 2 and explicit Euler diverges at 1 ms. Springs stay
explicit (symplectic: no numerical damping; the stiffest, the grip on a 0.36 kg hand,
has omega h ~ 0.24). Port kinematics are extrapolated linearly in position over the
sub-steps of one call. Port forces are the mean over the sub-steps, so the impulse given
to the motorcycle equals the impulse taken by the rider.

Speed: one evaluation is Pinocchio's forwardKinematics and ABA around two compiled
kernels (``kernels``: the contact wrenches; the joint actuators and wobbling masses),
which read and write Pinocchio's data in place through buffer views.
"""

from __future__ import annotations

import dataclasses
import logging
import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from cosim.models.mbs.batched import (
    buffer_view,
    quat_wxyz_to_matrix,
    quat_xyzw_to_matrix,
    rotvec_to_matrix,
)
from cosim.models.rider.actuators import DEFINED, TORQUE, ActuatorParams, JointActuators
from cosim.models.rider.anthropometry import anthropometry
from cosim.models.rider.contacts import (
    SEAT_FIELDS,
    gibbs_from_matrix,
    law_vector,
    seat_patch_moment,
)
from cosim.models.rider.kernels import (
    constant_views,
    euler_advance,
    evaluate,
    joint_angles,
    pack_constants,
    pack_layout,
    wobble_step_ratio,
)
from cosim.models.rider.model import PORTS, RiderModel, build_model
from cosim.models.rider.params import RiderParams, load_params
from cosim.models.rider.steering import arm_torques, felt_torque

logger = logging.getLogger(__name__)

#: rad/s or m/s: a generalised velocity beyond this is a diverging integration
RATE_DIVERGED = 1.0e3


@dataclass
class PortKinematics:
    """Kinematics of the five ports, rows in ``model.PORTS`` order, world frame.

    r (5, 3) m position; q (5, 4) orientation quaternion (w, x, y, z), port -> world;
    v (5, 3) m/s velocity; w (5, 3) rad/s angular velocity.
    """

    r: np.ndarray
    q: np.ndarray
    v: np.ndarray
    w: np.ndarray

    @staticmethod
    def at_rest(positions: dict[str, tuple[float, float, float]]) -> PortKinematics:
        """Ports at these world positions (m), axes aligned with the world, not moving."""
        r = np.array([positions[p] for p in PORTS], dtype=float)
        q = np.tile([1.0, 0.0, 0.0, 0.0], (5, 1))
        return PortKinematics(r, q, np.zeros((5, 3)), np.zeros((5, 3)))


_VIEWS = ("_oM", "_liR", "_vJ", "_fJ")


def angles_from_q(rm: RiderModel, q: np.ndarray) -> np.ndarray:
    """Joint angles (rad, ``rm.dof_names`` order) of a configuration q: angle
    coordinates, and rotation vectors of the spherical joints (``kernels.joint_angles``)."""
    th = np.empty(len(rm.dof_names))
    joint_angles(np.ascontiguousarray(q, dtype=float), rm.sph_q, rm.sph_dof, rm.ang_q,
                 rm.ang_dof, th)  # fmt: skip
    return th


def q_with_angles(rm: RiderModel, q: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """A copy of q with the joint coordinates set from angles (``rm.dof_names`` order)."""
    q = q.copy()
    q[rm.ang_q] = angles[rm.ang_dof]
    R = rotvec_to_matrix(angles[rm.sph_dof])
    for k in range(R.shape[0]):
        q[rm.sph_q[k]] = pin.Quaternion(R[k]).coeffs()
    return q


def _joint_index_maps(model: pin.Model) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, v) start indices of the free-flyer and the spherical joints, and (q, v)
    indices of every angle coordinate (revolute, universal): ``kernels.euler_advance``."""
    free, sph, lin = [], [], []
    for j in model.joints[1:]:
        kind = j.shortname()
        if kind == "JointModelFreeFlyer":
            free.append((j.idx_q, j.idx_v))
        elif kind == "JointModelSpherical":
            sph.append((j.idx_q, j.idx_v))
        elif kind in ("JointModelRX", "JointModelRY", "JointModelRZ", "JointModelUniversal"):
            lin.extend((j.idx_q + k, j.idx_v + k) for k in range(j.nq))
        else:
            raise ValueError(f"no Euler update for joint type {kind}")
    return tuple(np.array(x, dtype=np.int64).reshape(-1, 2) for x in (free, sph, lin))


def _joint_of(model: pin.Model, start, size, k: int) -> str:
    """The name of the joint whose coordinates (q or v: their start indices and sizes)
    hold index k."""
    return model.names[next(j for j in range(1, model.njoints)
                            if start[j] <= k < start[j] + size[j])]  # fmt: skip


def _actuator_params(rm: RiderModel) -> ActuatorParams:
    k, d, lim = [], [], []
    for spec in rm.joints:
        for _ in spec.dofs:
            k.append(spec.stiffness)
            d.append(spec.damping)
            lim.append(spec.torque_limit)
    return ActuatorParams(np.array(k), np.array(d), np.array(lim), rm.params.integral_time)


class RiderBody:
    """One rider: ``initialise(ports)`` once, then ``step(dt, ports)`` repeatedly.

    The hot path reads ``data`` and writes ``fext`` through numpy views of their C++
    buffers (``_bind_views``): replace neither; copies (``copy.deepcopy``, pickling) bind
    their own views."""

    def __init__(
        self,
        gender: str = "male",
        stature: float = 1.741,
        mass: float = 73.0,
        strength: float = 1.0,
        params: RiderParams | None = None,
        h_max: float = 1e-3,
    ) -> None:
        self.params = params if params is not None else load_params()
        self.rm = build_model(anthropometry(gender, stature, mass), self.params)
        m = self.rm.model
        self.model = m
        self.data = m.createData()
        self.h_max = float(h_max)
        #: s, the stability limit of the internal step times ``stability.SAFETY`` (set by
        #: ``init.initialise``: ``stable_step``); None: h_max alone
        self.h_stable: float | None = None
        self.q = pin.neutral(m)
        self.v = np.zeros(m.nv)
        self.a = np.zeros(m.nv)
        self.tau = np.zeros(m.nv)
        self.act = JointActuators(_actuator_params(self.rm), strength)
        #: the kernel's work array: anchors (seat x, y; feet x, y x 2; see the properties),
        #: the same at the end of the step being taken, the port reactions (5 x 6, world)
        self._work = np.zeros(42)
        self._bind_work_views()
        self._seat_p = np.zeros(len(SEAT_FIELDS))  #: seat law vector (strength-scaled)
        self.set_strength(strength)
        defined = set(self.params.defined_motion)
        self.defined_modes = np.array(
            [DEFINED if s.name in defined else 0 for s in self.rm.joints for _ in s.dofs],
            dtype=np.int8,
        )
        self.act.set_modes(self.defined_modes)
        self.fext = pin.StdVec_Force()
        for _ in range(m.njoints):
            self.fext.append(pin.Force.Zero())
        self.R_off = np.tile(np.eye(3), (2, 1, 1))  #: hand orientation in the grip frames
        g = self.rm.model.gravity.linear
        self.weight = self.rm.mass * float(np.linalg.norm(g))
        # contact body points in their joint frames, rows: seat, hands, feet
        self._pts_local = np.vstack(
            [self.rm.seat_centre[None, :], self.rm.hand_point, self.rm.foot_point]
        )
        self.port_F = np.zeros((5, 3))  #: N, force on the motorcycle at each port, world
        self.port_T = np.zeros((5, 3))  #: N m, torque on the motorcycle at each port, world
        self.port_W = np.zeros((5, 6))  #: [port_F, port_T] per port
        self.seat_penetration = 0.0  #: m

        self.disturbance = np.zeros(3)  #: N m, lumbus torque (lumbus joint axes)
        #: N m, steering torque the arms apply about the steering axis (``steering``)
        self.steer_torque = 0.0
        #: N m, the torque the hands put on the bars about the steering axis over the last
        #: step (``steering.felt_torque``; steering by torque)
        self.steer_felt = 0.0
        self._steer_axis_world = np.zeros(3)
        #: the internal step also follows the hardening wobbling masses (``step``)
        self.wobble_adaptive = True
        #: the pelvis orientation in the saddle frame when seated in the riding posture
        #: (``init.place_in_posture``; None: taken at the first seated evaluation)
        self.seat_neutral: np.ndarray | None = None
        self._patch = self.params.seat.patch_half_width > 0 or (
            self.params.seat.patch_half_length > 0)
        #: (3,) the steering axis in the grip port frames (``steering.steer_axis_local``)
        self.steer_axis = np.array([-math.sin(0.4538), 0.0, math.cos(0.4538)])
        names = self.rm.dof_names
        #: DOF indices (``rm.dof_names``) of each arm's shoulder, elbow and wrist
        self.arm_dofs = {side: np.array([i for i, n in enumerate(names) if n.startswith(
            (f"shoulder_{side}", f"elbow_{side}", f"wrist_{side}"))]) for side in
            ("left", "right")}  # fmt: skip
        self._arm_all = np.concatenate([self.arm_dofs["left"], self.arm_dofs["right"]])
        self._lumbus = np.array([self.rm.dof_names.index(f"lumbus_{a}") for a in "xyz"])
        self._arm_key: tuple | None = None
        self._build_fast()
        self.set_ports(PortKinematics.at_rest(self.params.ports))

    def _build_fast(self) -> None:
        """Constant arrays of the compiled step (``kernels``) and writable views into
        Pinocchio's data (``oMi``, ``liMi``, ``v``: refreshed in place by every
        forwardKinematics) and into ``fext``, which the kernels read and write."""
        rm = self.rm
        self._bind_views()
        self._ports = np.zeros((5, 13))  #: port rows (r, q wxyz, v, w), world
        self._ports[:, 3] = 1.0
        law = rm.wob_law
        self._layout = pack_layout(
            np.array(rm.contact_joint), rm.sph_q, rm.sph_dof, rm.ang_q, rm.ang_dof, rm.dof_v,
            rm.wob_q, rm.wob_v, np.array([rm.wob_joint[s] for s in rm.wob_segments]),
            self._lumbus,
        )  # fmt: skip
        self._consts = pack_constants(
            self._pts_local, self._seat_p, law_vector(self.params.grip),
            law_vector(self.params.peg), [law.se_ct, law.se_cr, law.se_dt, law.se_dr],
            np.zeros((4, len(rm.dof_names))), [law.c6, law.cnl6, law.d6, law.dnl6],
        )  # fmt: skip
        self._bind_const_views()
        self._joint_kinds = _joint_index_maps(self.model)
        #: outputs: pelvis joint, head joint, their output points (joint frames)
        self._out_frames = (
            rm.seg_joint["pelvis"], rm.seg_joint["head"], pin.SE3.Identity(),
            pin.SE3(np.eye(3), np.asarray(rm.anthro.segments["head"].com, float)),
        )  # fmt: skip

    #: attributes that are views into ``_work`` and ``_consts`` (rebound after a copy)
    _PACKED = ("_anchors", "_anchors_new", "_react", "_pts_local", "_seat_p", "_grip_p",
               "_peg_p", "_wob_exp", "_gains", "_wob_coef")

    def _bind_work_views(self) -> None:
        w = self._work
        self._anchors, self._anchors_new, self._react = w[0:6], w[6:12], w[12:42].reshape(5, 6)

    def _bind_const_views(self) -> None:
        v = constant_views(self._consts, len(self.rm.dof_names), len(self.rm.wob_segments))
        self._pts_local, self._seat_p, self._grip_p, self._peg_p = (
            v["points"], v["seat"], v["grip"], v["peg"])
        self._wob_exp, self._gains, self._wob_coef = v["wob_exp"], v["gains"], v["wob_coef"]

    def _bind_views(self) -> None:
        """The views into ``data`` and ``fext`` (again after a copy: see __setstate__)."""
        m, d = self.model, self.data
        nj = m.njoints
        #: (njoints, 12): joint placement in the world, R column by column, then t
        self._oM = buffer_view(d.oMi[0].rotation, d.oMi[1].rotation, nj, 12)
        #: (njoints, 9): rotation relative to the parent joint, column by column
        self._liR = buffer_view(d.liMi[0].rotation, d.liMi[1].rotation, nj, 9)
        #: (njoints, 6): spatial velocity (linear, angular), joint frame
        self._vJ = buffer_view(d.v[0].vector, d.v[1].vector, nj, 6)
        #: (njoints, 6): external wrench (force, torque about the joint origin), joint frame
        self._fJ = buffer_view(self.fext[0].vector, self.fext[1].vector, nj, 6)
        self._check_views()

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        for k in _VIEWS + self._PACKED:  # views: into the C++ buffers of this instance's
            state.pop(k, None)  # data and fext, into its work and constant arrays
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._bind_views()
        self._bind_work_views()
        self._bind_const_views()

    def _check_views(self) -> None:
        """The buffer views must read what Pinocchio's accessors return (layout check).
        Leaves ``data`` at a random state and ``fext`` at zero."""
        m, d = self.model, self.data
        rng = np.random.default_rng(0)
        pin.forwardKinematics(m, d, pin.randomConfiguration(m, -np.ones(m.nq), np.ones(m.nq)),
                              rng.normal(size=m.nv))  # fmt: skip
        for j in range(m.njoints):
            ok = (
                np.array_equal(self._oM[j, :9].reshape(3, 3).T, d.oMi[j].rotation)
                and np.array_equal(self._oM[j, 9:], d.oMi[j].translation)
                and np.array_equal(self._liR[j].reshape(3, 3).T, d.liMi[j].rotation)
                and np.array_equal(self._vJ[j], d.v[j].vector)
            )
            self._fJ[j] = rng.normal(size=6)
            if not ok or not np.array_equal(self._fJ[j], self.fext[j].vector):
                raise RuntimeError("unexpected memory layout of Pinocchio's data or fext")
        self._fJ[:] = 0.0

    # ----------------------------------------------------------------- accessors
    @property
    def strength(self) -> float:
        return self.act.strength

    def set_strength(self, strength: float) -> None:
        """Muscle tension factor: joint impedances x strength (paper section 3.2); the
        buttock tissue under the pelvis (seat C_z, D_z) x strength^tissue_exponent."""
        self.act.set_strength(strength)
        seat = self.params.seat
        k = float(strength) ** self.params.tissue_exponent
        self.seat = dataclasses.replace(seat, C_z=seat.C_z * k, D_z=seat.D_z * k)
        self._seat_p[:] = law_vector(self.seat)
        if getattr(self, "h_stable", None) is not None:
            self.h_stable = self.stable_step()

    def stable_step(self) -> float:
        """s: ``stability.SAFETY`` times the smallest modal stability limit of the
        semi-implicit Euler step at the current configuration (``stability``)."""
        from cosim.models.rider.stability import SAFETY, rider_limit

        return SAFETY * rider_limit(self)

    @property
    def h_internal_max(self) -> float:
        """s, the largest internal step: h_max, or the stable step if smaller."""
        return self.h_max if self.h_stable is None else min(self.h_max, self.h_stable)

    @property
    def joint_angles(self) -> np.ndarray:
        """(35,) rad, ``rm.dof_names`` order: universal/revolute angles, and for spherical
        joints the rotation vector components of the joint rotation (joint frame axes)."""
        return angles_from_q(self.rm, self.q)

    @property
    def joint_torques(self) -> np.ndarray:
        """(35,) N m, last actuator torques, ``rm.dof_names`` order."""
        return self.act.tau

    def joint_errors(self) -> np.ndarray:
        """(35,) rad: reference - q for angles; for spherical joints -g with g the Gibbs
        vector 2 tan(a/2) n of R_ref^T R (child frame; equals the rotation vector a n
        within 1 % up to 0.35 rad and hardens beyond, a conservative law)."""
        rm, q = self.rm, self.q
        ref = self.act.reference()
        e = np.empty(len(rm.dof_names))
        e[rm.ang_dof] = ref[rm.ang_dof] - q[rm.ang_q]
        R = rotvec_to_matrix(ref[rm.sph_dof]).transpose(0, 2, 1) @ quat_xyzw_to_matrix(
            q[rm.sph_q])
        e[rm.sph_dof] = -gibbs_from_matrix(R)
        return e

    @property
    def seat_anchor(self) -> tuple[float, float]:
        """m, the seat friction bristle's anchor on the saddle plane (x, y, saddle frame)."""
        return float(self._anchors[0]), float(self._anchors[1])

    @seat_anchor.setter
    def seat_anchor(self, xy: tuple[float, float]) -> None:
        self._anchors[0:2] = xy

    @property
    def peg_anchor(self) -> np.ndarray:
        """(2, 2) m, the feet's tangential anchors (x, y) in the peg frames (a view:
        writes set them)."""
        return self._anchors[2:].reshape(2, 2)

    @peg_anchor.setter
    def peg_anchor(self, xy: np.ndarray) -> None:
        self._anchors[2:] = np.asarray(xy, float).reshape(4)

    # ----------------------------------------------------------------- dynamics
    def _acceleration(self, h: float, s_ext: float = 0.0) -> np.ndarray:
        """Generalised acceleration at (q, v) with the current port state, the port
        positions extrapolated by s_ext (s) at their velocities.

        Side results: ``_react`` (force and torque on the motorcycle at each port,
        world), ``tau``, ``fext`` (the contact wrenches in the joint frames),
        ``act.tau``, ``act.integ`` (advanced by h), ``seat_penetration`` and the
        anchors at the end of the step (``_anchors_new``). One forwardKinematics, the
        two compiled kernels of ``kernels``, one ABA."""
        m, d, q, v = self.model, self.data, self.q, self.v
        pin.forwardKinematics(m, d, q, v)
        self._update_law(h)
        act = self.act
        self.seat_penetration = evaluate(
            self._oM, self._vJ, self._fJ, self._liR, q, v, self.tau, self._ports, s_ext,
            self.R_off, h, self._layout, self._consts, self._work, act.mode, act.set_value,
            act.q0, act.torque_in, act.bias, self.disturbance, act.integ, act.tau,
        )  # fmt: skip
        if self.seat_penetration > 0.0 and self._patch:
            self._seat_patch()
        return pin.aba(m, d, q, v, self.tau, self.fext)

    def _seat_patch(self) -> None:
        """Add the saddle contact patch's moment (``contacts.seat_patch_moment``) to the
        pelvis' external wrench and its opposite to the saddle port's reaction."""
        j = self.rm.contact_joint[0]
        Rp = self._oM[j, :9].reshape(3, 3).T
        P = self._ports[0]
        Rs = quat_wxyz_to_matrix(P[None, 3:7] / np.linalg.norm(P[3:7]))[0]
        if self.seat_neutral is None:
            self.seat_neutral = Rs.T @ Rp
        N = max(0.0, -float(Rs[:, 2] @ self._react[0, :3]))
        M = seat_patch_moment(Rs, Rp, self.seat_neutral, Rp @ self._vJ[j, 3:6] - P[10:13],
                              N, self.seat)  # fmt: skip
        self._fJ[j, 3:6] += Rp.T @ M
        self._react[0, 3:6] -= M

    def _update_law(self, h: float) -> None:
        """Actuator gains of the kernel and the armature h D on the joint and wobbler
        DOFs (implicit linear damping), when h, the strength or a mode changed."""
        act = self.act
        key = (h, act.strength, act.mode.tobytes())
        if key == self._arm_key:
            return
        rm = self.rm
        self._gains[:] = (act.K, act.D, act.KI, act.p.torque_limit)
        arm = np.zeros(self.model.nv)
        arm[rm.dof_v] = np.where(act.mode == TORQUE, 0.0, h * act.D)
        law = rm.wob_law
        arm[rm.wob_v] = h * np.hstack((law.k_d, law.kr_d))
        self.model.armature[:] = arm
        self._arm_key = key

    def set_velocity(self, v_world: np.ndarray) -> None:
        """Whole body translating at v_world (m/s, world frame), no relative motion."""
        self.v = np.zeros(self.model.nv)
        R = pin.Quaternion(self.q[3:7]).matrix()  # pelvis -> world
        self.v[0:3] = R.T @ np.asarray(v_world, float)

    def set_ports(self, ports: PortKinematics) -> None:
        """Port state for the next steps (world frame)."""
        self.set_port_rows(np.hstack((ports.r, ports.q, ports.v, ports.w)))

    def set_port_rows(self, P: np.ndarray) -> None:
        """Port state from a (5, 13) array, rows in ``model.PORTS`` order: position r (m),
        orientation quaternion (w, x, y, z; normalised where used), velocity v (m/s),
        angular velocity w (rad/s), world frame (the FMU's input layout)."""
        self._ports[:] = P

    def step(self, dt: float, ports: PortKinematics | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Advance by dt (s) with the ports moving as given at the step start (positions
        extrapolated linearly over sub-steps; None: keep the last port state).

        Returns (F, T) (5, 3) world: mean force and torque the rider applies to the
        motorcycle at each port point over the step (also in ``port_F``, ``port_T``).
        """
        if ports is not None:
            self.set_ports(ports)
        if self.steer_torque:
            self._steer_bias()
        elif self.act.bias[self._arm_all].any():
            self.act.bias[self._arm_all] = 0.0
        n = max(1, math.ceil(dt / self.h_internal_max - 1e-9))
        r = 1.0
        if self.wobble_adaptive:
            r = wobble_step_ratio(self.q, self.v, self.rm.wob_q, self.rm.wob_v,
                                  self._wob_coef, self._wob_exp, self.rm.wob_law.mass6)
        if r < 1.0:  # the hardening wobbling masses want a smaller step (their limit)
            n = max(n, math.ceil(dt / (self.h_internal_max * r) - 1e-9))
        h = dt / n
        self._advance(self._acceleration(h), h)
        W = self._react.copy()
        for i in range(1, n):  # mean reactions over the sub-steps (equal lengths)
            self._advance(self._acceleration(h, i * h), h)
            W += self._react
        if n > 1:
            W /= n
        self.port_W = W  #: (5, 6): port_F and port_T side by side (the FMU's output rows)
        if self.steer_torque:
            self.steer_felt = felt_torque(self._ports[1:3, 0:3], W[1:3], self._steer_axis_world)
        self.port_F, self.port_T = W[:, :3], W[:, 3:]
        return self.port_F, self.port_T

    def state_reason(self, t: float) -> str | None:
        """Why the simulation should end at time ``t`` (s), or None: q or v not finite, or
        a generalised velocity beyond ``RATE_DIVERGED`` (a diverging integration; joint
        rates of the body stay below ~50 rad/s), naming the Pinocchio joint of the first
        bad coordinate (a bone joint, ``pelvis`` or ``wobble_<segment>``)."""
        q, v = self.q, self.v
        total = float(q.sum() + v.sum())
        if math.isfinite(total) and float(np.abs(v).max()) < RATE_DIVERGED:
            return None
        m = self.model
        for name, x, start, size in (("q", q, m.idx_qs, m.nqs), ("v", v, m.idx_vs, m.nvs)):
            bad = np.flatnonzero(~np.isfinite(x))
            if bad.size:
                return (f"state not finite at t = {t:.3f} s (first: {name}[{bad[0]}], joint "
                        f"{_joint_of(m, start, size, int(bad[0]))})")
        k = int(np.argmax(np.abs(v)))
        return (f"state diverging at t = {t:.3f} s (v[{k}] = {v[k]:.3g}, joint "
                f"{_joint_of(m, m.idx_vs, m.nvs, k)})")

    def _steer_bias(self) -> None:
        """The arm torques of ``steer_torque`` at the step start into ``act.bias``."""
        w, x, y, z = self._ports[1, 3:7] / np.linalg.norm(self._ports[1, 3:7])
        R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                      [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                      [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
        self._steer_axis_world = R @ self.steer_axis
        tau = arm_torques(self, self.steer_torque, self._steer_axis_world)
        self.act.bias[self._arm_all] = tau[self._arm_all]

    def _advance(self, a: np.ndarray, h: float) -> None:
        """Semi-implicit Euler over h with acceleration a."""
        self._anchors[:] = self._anchors_new
        q_new = np.empty_like(self.q)
        euler_advance(self.q, self.v, a, h, *self._joint_kinds, q_new)
        self.q = q_new
        self.a = a

    # ----------------------------------------------------------------- outputs
    def outputs(self) -> dict[str, np.ndarray]:
        """Pelvis and head kinematic accelerations (m/s^2, no gravity, segment frame axes;
        pelvis frame origin = mid-hip, head at its CoM), body CoM (m, world)."""
        m, d = self.model, self.data
        pin.forwardKinematics(m, d, self.q, self.v, self.a)
        jp, jh, origin, head_com = self._out_frames
        ap = pin.getFrameClassicalAcceleration(m, d, jp, origin, pin.LOCAL).linear
        ah = pin.getFrameClassicalAcceleration(m, d, jh, head_com, pin.LOCAL).linear
        # the CoM from the placements just computed (same as centerOfMass(m, d, q))
        com = pin.centerOfMass(m, d, pin.KinematicLevel.POSITION, False)
        return {"pelvis_a": ap.copy(), "head_a": ah.copy(), "com": com.copy()}
