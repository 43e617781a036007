"""Rider-motorcycle contact laws: grips (eq. 3), seat (eq. 4), footpegs.

All quantities in the world frame (ISO 8855, z up) unless named ``*_p`` (port frame).
Every function returns the force (N) and torque (N m) acting on the rider's body at the
body contact point; the motorcycle receives the opposite (see ``body.RiderBody``).
The vectorised numpy laws here are the readable reference; the seat and peg laws the
body's compiled step uses (``kernels``) are the ``njit`` functions ``seat_law`` and
``peg_law``, which ``seat_force`` and ``peg_forces_scalar`` wrap.
"""

from __future__ import annotations

import math

import numpy as np

from cosim.models.mbs.jit import njit
from cosim.models.rider.params import GripSpec, PegSpec, SeatSpec


def _gibbs_map() -> np.ndarray:
    """(9, 4) map vec(R) -> [vee(R - R^T), 1 + trace R] (the offset 1 added separately)."""
    M = np.zeros((3, 3, 4))
    for k, (i, j) in enumerate(((2, 1), (0, 2), (1, 0))):
        M[i, j, k], M[j, i, k] = 1.0, -1.0
    for i in range(3):
        M[i, i, 3] = 1.0
    return M.reshape(9, 4)


_GIBBS = _gibbs_map()


def gibbs_from_matrix(R: np.ndarray) -> np.ndarray:
    """(n, 3, 3) rotations -> (n, 3) Gibbs vectors 2 tan(a/2) n = 2 vee(R - R^T) /
    (1 + tr R) (rad for small a; within 1 % of the rotation vector a n up to 0.35 rad)."""
    y = R.reshape(-1, 9) @ _GIBBS
    return y[:, :3] * (2.0 / (1.0 + y[:, 3:4]))


def grip_forces(
    spec: GripSpec, dr: np.ndarray, dv: np.ndarray, R_err: np.ndarray, dw: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 3 for n hands: linear 6-component spring-damper per axis of the grip frame.

    dr, dv (n, 3): hand grip point position and velocity relative to the grip port point,
    grip frame (translational offset 0: the grip point sits on the port); R_err (n, 3, 3):
    hand orientation in the grip frame times the transposed rest orientation (rotational
    offset), whose Gibbs vector is the rotation of eq. 3; dw (n, 3): hand angular velocity
    relative to the grip, grip frame. Returns force and torque on the hand, grip frame.
    """
    th = gibbs_from_matrix(R_err)
    return -(spec.C_t * dr + spec.D_t * dv), -(spec.C_r * th + spec.D_r * dw)


def peg_forces(
    spec: PegSpec, dr: np.ndarray, dv: np.ndarray, anchor_p: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Footpeg contact for n feet: force (n, 3) on the foot, peg frame, and the anchors.

    dr, dv (n, 3): foot contact point relative to the peg point (top of the peg), peg
    frame. Normal (z): one-sided spring-damper on the penetration -dr_z, no pull.
    Tangential (x, y): spring-damper to the anchor point ``anchor_p`` (n, 2), magnitude
    limited to mu x normal force; while limited, the anchor follows the foot (the boot
    slides). Returns (force, new anchors); the caller keeps the anchors after a step.
    """
    pen = -dr[:, 2]
    N = np.maximum((spec.C_n * pen - spec.D_n * dv[:, 2]) * (pen > 0.0), 0.0)
    ft = -(spec.C_t * (dr[:, :2] - anchor_p) + spec.D_t * dv[:, :2])
    mag = np.sqrt((ft * ft).sum(axis=1))
    k = np.minimum(1.0, spec.mu * N / np.maximum(mag, 1e-12))
    # slipping: anchor where the spring alone would give the limited force
    anchor = np.where((k < 1.0)[:, None], dr[:, :2] + k[:, None] * ft / spec.C_t, anchor_p)
    return np.column_stack((ft * k[:, None], N)), anchor


#: parameter vectors of the compiled laws (``seat_law``, ``peg_law``), field order
SEAT_FIELDS = ("radius", "C_z", "D_z", "l_dt", "mu", "v_reg", "C_t", "D_t")
PEG_FIELDS = ("C_n", "D_n", "C_t", "D_t", "mu")
GRIP_FIELDS = ("C_t", "D_t", "C_r", "D_r")


def implicit_damping(params) -> np.ndarray:
    """(5, 2), contact rows in ``contract.PORTS`` order: the damping the body's step
    takes implicitly (``data``), translational (N s/m, isotropic) and rotational
    (N m s/rad, isotropic) of ``params`` (``params.RiderParams``): the grips' rotational
    D_r (eq. 3, isotropic per axis: on the hand's small rotational inertia it set the
    internal step) and the pegs' min(D_n, D_t) (the isotropic part of their law: the
    feet's modes on the pegs set it next). The grips' translational damper stays
    explicit: its implicit part, an added mass of h D_t on each hand moving with the
    light steering assembly one communication step behind, excited a 12 Hz steering
    oscillation of 1-2.6 deg in the ride; the seat's too (its normal damper acts while
    compressing only, and the heavy pelvis does not limit the step)."""
    g, p = params.grip, params.peg
    out = np.zeros((5, 2))
    out[1:3, 1] = g.D_r
    out[3:5, 0] = min(p.D_n, p.D_t)
    return out


def law_vector(spec: SeatSpec | PegSpec | GripSpec) -> np.ndarray:
    """The float parameter vector of a contact spec in its law's field order."""
    fields = {SeatSpec: SEAT_FIELDS, PegSpec: PEG_FIELDS, GripSpec: GRIP_FIELDS}[type(spec)]
    return np.array([float(getattr(spec, f)) for f in fields])


@njit
def peg_law(
    p: np.ndarray, rx: float, vx: float, ry: float, vy: float, rz: float, vz: float,
    ax: float, ay: float,
) -> tuple[float, float, float, float, float]:  # fmt: skip
    """``peg_forces`` for one foot in plain floats: p = ``law_vector(PegSpec)``; the foot
    point (r) and velocity (v) relative to the peg point, peg frame; the tangential
    anchor (ax, ay). Returns (F_x, F_y, F_z) on the foot and the new anchor."""
    c_n, d_n, c_t, d_t, mu = p[0], p[1], p[2], p[3], p[4]
    pen = -rz
    N = c_n * pen - d_n * vz if pen > 0.0 else 0.0
    N = N if N > 0.0 else 0.0
    fx = -(c_t * (rx - ax) + d_t * vx)
    fy = -(c_t * (ry - ay) + d_t * vy)
    mag = math.hypot(fx, fy)
    lim = mu * N
    if mag > lim:  # slipping: the anchor where the spring alone gives the limited force
        k = lim / mag
        fx, fy = fx * k, fy * k
        ax, ay = rx + fx / c_t, ry + fy / c_t
    return fx, fy, N, ax, ay


def peg_forces_scalar(
    spec: PegSpec, rel: list, anchor: np.ndarray
) -> tuple[list[list[float]], np.ndarray]:
    """``peg_forces`` through the compiled law ``peg_law`` for the two feet.

    rel: per foot [[dr_x, dv_x], [dr_y, dv_y], [dr_z, dv_z]] in the peg frame; anchor
    (2, 2). Returns the forces [[F_x, F_y, F_z]] x 2 on the feet (peg frames) and the new
    anchors (a new array; ``anchor`` is not written)."""
    p = law_vector(spec)
    out, new = [], np.array(anchor, dtype=float)
    for k in range(2):
        (rx, vx), (ry, vy), (rz, vz) = rel[k]
        fx, fy, fz, new[k, 0], new[k, 1] = peg_law(p, rx, vx, ry, vy, rz, vz, *new[k])
        out.append([fx, fy, fz])
    return out, new


def seat_force(
    spec: SeatSpec, z0: float, zd: float, st: tuple[float, float], vt: tuple[float, float],
    anchor: tuple[float, float], h: float,
) -> tuple[float, float, float, float, float, float]:  # fmt: skip
    """Eq. 4: sphere on the saddle plane, in the saddle frame (z = plane normal).

    z0 (m): gap between the sphere and the plane now (negative: penetration); zd (m/s):
    its rate; st, vt: position and sliding velocity (x, y) of the sphere's lowest point on
    the plane; anchor: the tangential bristle's anchor (x, y) on the plane; h (s): the
    step over which the anchor creeps. The law itself is ``seat_law`` (compiled).

    Returns (F_x, F_y, F_z) on the rider (saddle frame), the penetration (m) and the
    anchor at the end of the step.
    """
    return seat_law(law_vector(spec), float(z0), float(zd), float(st[0]), float(st[1]),
                    float(vt[0]), float(vt[1]), float(anchor[0]), float(anchor[1]),
                    float(h))  # fmt: skip


@njit
def seat_law(
    p: np.ndarray, z0: float, zd: float, sx: float, sy: float, vx: float, vy: float,
    ax: float, ay: float, h: float,
) -> tuple[float, float, float, float, float, float]:  # fmt: skip
    """``seat_force`` in plain floats, p = ``law_vector(SeatSpec)``.

    Normal: N = C_z p + Fd with Fd = -D_z zd ramp(p / l_dt) while compressing (zd < 0)
    only, N >= 0, where p is the penetration. Contact onset and release are located
    inside the step: p is the mean of the penetration max(-z, 0) over the window
    t +- h/2 around the instant the force stands for in the semi-implicit Euler scheme
    (its velocity update spans that window), with z linear in time at the rate zd. Away
    from the surface p = -z0; across it the force starts at the sub-step instant the
    sphere meets the plane instead of at the next step (an elastic drop at omega h = 0.4
    rebounds to 0.1 % whatever the onset phase, against 2 % for p = -z0; h = 0 gives
    that point law).

    Tangential: eq. 4's velocity-regularised Coulomb friction mu N (u/v_reg)(2 - u/v_reg)
    (u < v_reg; mu N above) acts on the slip speed u of the anchor of a tangential
    spring-damper (C_t, D_t) in series: the anchor moves at the u for which the friction
    equals the elastic bristle force, and follows the contact point when the bristle
    force reaches mu N. Out of contact the anchor sits under the sphere.
    """
    c_z, d_z, l_dt, mu, v_reg, c_t, d_t = p[1], p[2], p[3], p[4], p[5], p[6], p[7]
    pen = -z0
    if h > 0.0:
        half = 0.5 * zd * h
        lo, hi = (pen - abs(half), pen + abs(half))
        if lo < 0.0:
            pen = hi * hi / (2.0 * (hi - lo)) if hi > 0.0 else 0.0
    if pen <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, sx, sy
    N = c_z * pen
    if zd < 0.0:
        N -= d_z * zd * min(pen / l_dt, 1.0)
    N = max(N, 0.0)
    limit = mu * N
    ex, ey = sx - ax, sy - ay
    el = c_t * math.hypot(ex, ey)  # elastic bristle force magnitude
    fx = -c_t * ex - d_t * vx
    fy = -c_t * ey - d_t * vy
    f = math.hypot(fx, fy)
    if f > limit:  # sliding: friction at its Coulomb value, the anchor follows
        k = limit / f
        fx, fy = fx * k, fy * k
        ax, ay = sx + fx / c_t, sy + fy / c_t
    elif el > 0.0 and limit > 0.0:  # sticking: creep at the regularised slip speed
        r = min(el / limit, 1.0)
        u = v_reg * (1.0 - math.sqrt(1.0 - r))  # inverse of mu N x (2 - x), x = u/v_reg
        step = min(u * h, el / c_t)
        ax = ax + step * ex * c_t / el
        ay = ay + step * ey * c_t / el
    return fx, fy, N, pen, ax, ay



def seat_patch_moment(R_saddle: np.ndarray, R_pelvis: np.ndarray, R_neutral: np.ndarray,
                      w_rel: np.ndarray, N: float, seat: SeatSpec) -> np.ndarray:
    """N m, world: the moment the saddle's contact patch puts on the pelvis (the rider's
    on the motorcycle is its opposite): ``seat_patch_law`` with the seat spec's C_z,
    D_z and patch half-extents."""
    return seat_patch_law(np.ascontiguousarray(R_saddle, float),
                          np.ascontiguousarray(R_pelvis, float),
                          np.ascontiguousarray(R_neutral, float),
                          np.ascontiguousarray(w_rel, float), float(N), seat.C_z, seat.D_z,
                          seat.patch_half_width, seat.patch_half_length)  # fmt: skip


@njit
def seat_patch_law(Rs: np.ndarray, Rp: np.ndarray, neutral: np.ndarray, w_rel: np.ndarray,
                   N: float, C_z: float, D_z: float, b_w: float, b_l: float) -> np.ndarray:
    """N m, world: the saddle patch's moment on the pelvis. Rs, Rp: saddle port and
    pelvis orientations (world); neutral: the pelvis in the saddle frame when seated in
    the riding posture; w_rel (rad/s, world): the pelvis' angular velocity minus the
    saddle's; N (N): the seat's normal force. About the saddle's x (roll) and y (pitch):
    -(C_z e + D_z e') b^2 with e the rotation vector of the pelvis from its neutral
    seating (saddle frame) and b the patch half-width b_w (x) or half-length b_l (y),
    each limited to N b; none about the normal."""
    e = _log3(Rs.T @ Rp @ neutral.T)
    de = Rs.T @ w_rel
    m = np.zeros(3)
    for a in range(2):
        b = b_w if a == 0 else b_l
        x = -(C_z * e[a] + D_z * de[a]) * b * b
        lim = N * b
        m[a] = min(max(x, -lim), lim)
    return Rs @ m


@njit
def _log3(R: np.ndarray) -> np.ndarray:
    """Rotation vector of a rotation matrix (angle below pi)."""
    c = 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)
    c = min(1.0, max(-1.0, c))
    a = math.acos(c)
    v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    f = 0.5 if a < 1e-8 else 0.5 * a / math.sin(a)
    return f * v
