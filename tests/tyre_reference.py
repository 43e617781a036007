"""World-frame reference implementation of the tyre equations of
``cosim.models.motorcycle.tyre`` (the tests check the model's compiled wheel-frame
kernel against it), and :func:`wheel_frame_evaluator`, the kernel on plain floats."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from cosim.models.motorcycle.params import Tyre
from cosim.models.motorcycle.tyre import N_RESULTS, TyreOutputs, tyre_constants, wheel_frame


def _mf(x: float, B: float, C: float, E: float) -> float:
    """Magic Formula shape ``sin(C atan(Bx - E (Bx - atan Bx)))`` (unit peak)."""
    bx = B * x
    return math.sin(C * math.atan(bx - E * (bx - math.atan(bx))))


class TyreResult:
    """Outputs of one tyre evaluation (world frame unless stated).

    ``F`` force on the wheel (N), ``M`` moment on the wheel about its centre (N m) (both
    set only by :func:`evaluate`; the wheel-frame evaluator returns the wrench instead),
    ``forces_contact`` (F_x, F_y, F_z) in the contact frame (N), ``contact`` contact
    point on the road (m), ``du`` (du_x/dt, du_y/dt) (m/s), ``u`` deflections used (m),
    ``delta`` penetration (m), ``gamma`` camber (rad), ``V_x`` running speed (m/s),
    ``V_sx`` longitudinal slip velocity (m/s).
    """

    __slots__ = ("F", "M", "forces_contact", "contact", "du", "u", "delta", "gamma", "V_x",
                 "V_sx")


def evaluate(t: Tyre, c: tuple, a: tuple, vc: tuple, w: tuple, h: float, n: tuple,
             u_x: float, u_y: float, h_step: float = 0.0) -> TyreResult:
    """Evaluate the tyre: wheel centre ``c`` (m), spin axis ``a`` (unit), centre velocity
    ``vc`` (m/s), wheel angular velocity ``w`` (rad/s), road height ``h`` (m) and unit
    normal ``n`` at the contact, carcass deflections ``u_x``, ``u_y`` (m).

    With ``h_step > 0`` (s) the deflections are first advanced by one explicit step
    with the current slip velocity and the forces use the advanced values (the ordering
    of semi-implicit Euler: deflections, like positions, are updated with the newest
    velocities); ``res.u`` holds the deflections the forces were computed with."""
    ax, ay, az = a
    nx, ny, nz = n
    na = ax * nx + ay * ny + az * nz
    # d: in the wheel plane, pointing down along -n
    dx, dy, dz = na * ax - nx, na * ay - ny, na * az - nz
    dn = math.sqrt(dx * dx + dy * dy + dz * dz)
    dx, dy, dz = dx / dn, dy / dn, dz / dn
    rc = t.radius - t.crown_radius
    rho = t.crown_radius
    px = c[0] + rc * dx - rho * nx
    py = c[1] + rc * dy - rho * ny
    pz = c[2] + rc * dz - rho * nz
    # signed height of P above the road plane through (px, py, h) with normal n
    s = nz * (pz - h)
    res = TyreResult()
    res.gamma = math.asin(max(-1.0, min(1.0, na)))
    # contact point on the road surface
    px, py, pz = px - s * nx, py - s * ny, pz - s * nz
    res.contact = (px, py, pz)
    # contact frame x_c = unit(a x n), y_c = n x x_c
    xx, xy, xz = ay * nz - az * ny, az * nx - ax * nz, ax * ny - ay * nx
    xn = math.sqrt(xx * xx + xy * xy + xz * xz)
    xx, xy, xz = xx / xn, xy / xn, xz / xn
    yx, yy, yz = ny * xz - nz * xy, nz * xx - nx * xz, nx * xy - ny * xx
    # material velocity of the wheel at the contact point
    rx, ry, rz = px - c[0], py - c[1], pz - c[2]
    wx, wy, wz = w
    vpx = vc[0] + wy * rz - wz * ry
    vpy = vc[1] + wz * rx - wx * rz
    vpz = vc[2] + wx * ry - wy * rx
    V_x = vc[0] * xx + vc[1] * xy + vc[2] * xz
    res.V_x = V_x
    V_sx = vpx * xx + vpy * xy + vpz * xz
    V_sy = vpx * yx + vpy * yy + vpz * yz
    res.V_sx = V_sx
    delta = -s
    res.delta = delta
    absV = abs(V_x)
    # carcass deflections (transient slip)
    sig_y, sig_x = t.relaxation_length, t.relaxation_length_x
    # below v_min the carcass still relaxes (rate v_min / sigma): no undamped
    # standstill oscillation of the carcass spring
    Vr = absV if absV > t.v_min else t.v_min
    # airborne: no slip input, the deflections only relax
    sy, sx = (V_sy, V_sx) if delta > 0.0 else (0.0, 0.0)
    du_y = -sy - Vr * u_y / sig_y if sig_y > 0.0 else 0.0
    du_x = -sx - Vr * u_x / sig_x if sig_x > 0.0 else 0.0
    res.du = (du_x, du_y)
    if h_step > 0.0:
        u_x += h_step * du_x
        u_y += h_step * du_y
    res.u = (u_x, u_y)
    if delta <= 0.0:
        res.F = (0.0, 0.0, 0.0)
        res.M = (0.0, 0.0, 0.0)
        res.forces_contact = (0.0, 0.0, 0.0)
        return res
    Fz = t.k_radial * delta - t.c_radial * (vpx * nx + vpy * ny + vpz * nz)
    if Fz < 0.0:
        Fz = 0.0
    Fx = Fy = Mz = 0.0
    if t.model != "none" and Fz > 0.0:
        alpha = u_y / sig_y if sig_y > 0.0 else -V_sy / Vr
        kappa = u_x / sig_x if sig_x > 0.0 else -V_sx / Vr
        gam = res.gamma
        if t.model == "linear":
            Fy = Fz * (t.C_alpha * alpha - t.C_gamma * gam)
            Fx = Fz * t.C_kappa * kappa
        else:
            D = t.mu * Fz
            By = t.C_alpha / (t.C_y * t.mu)
            Bg = t.C_gamma / (t.C_y * t.mu)
            bx = By * alpha
            arg = math.atan(bx - t.E_y * (bx - math.atan(bx))) - math.atan(Bg * gam)
            Fy = D * math.sin(t.C_y * arg)
            Fx = D * _mf(kappa, t.C_kappa / (t.C_x * t.mu), t.C_x, t.E_x)
            F2 = Fx * Fx + Fy * Fy
            if F2 > D * D:
                r = D / math.sqrt(F2)
                Fx *= r
                Fy *= r
        if t.trail_pneumatic:
            ka = t.C_alpha * alpha / t.mu
            Mz -= t.trail_pneumatic * Fz * t.C_alpha * alpha / (1.0 + ka * ka)
        if t.C_twist:
            Mz -= t.C_twist * Fz * gam
    res.forces_contact = (Fx, Fy, Fz)
    Fwx = Fx * xx + Fy * yx + Fz * nx
    Fwy = Fx * xy + Fy * yy + Fz * ny
    Fwz = Fx * xz + Fy * yz + Fz * nz
    res.F = (Fwx, Fwy, Fwz)
    Mx = ry * Fwz - rz * Fwy + Mz * nx
    My = rz * Fwx - rx * Fwz + Mz * ny
    Mzw = rx * Fwy - ry * Fwx + Mz * nz
    if t.rolling_resistance:
        # rolling resistance: moment about the spin axis opposing the rolling
        My_r = -t.rolling_resistance * Fz * math.sqrt(rx * rx + ry * ry + rz * rz) * math.tanh(
            V_x / t.v_min)
        Mx += My_r * ax
        My += My_r * ay
        Mzw += My_r * az
    res.M = (Mx, My, Mzw)
    return res


#: signature of the wheel-frame evaluator, see :func:`wheel_frame_evaluator`
WheelFrameEvaluator = Callable[..., tuple[TyreOutputs, tuple[float, ...]]]


def wheel_frame_evaluator(t: Tyre) -> WheelFrameEvaluator:
    """:func:`wheel_frame` for tyre ``t`` on plain floats (tests and one-off uses; the
    model calls the kernel on its arrays).

    Returns ``f(Rc, c, vl, h, n, u_x, u_y, h_step) -> (res, wrench)`` with ``Rc`` the
    wheel frame's rotation (body -> world) as 9 floats in column-major order, ``c`` its
    origin = wheel centre (m, world), ``vl`` its spatial velocity (6 floats), ``h``,
    ``n`` road height (m) and unit normal (world), ``u_x``, ``u_y``, ``h_step`` as in
    :func:`evaluate`; ``wrench`` is a 6-tuple and ``res`` a :class:`TyreOutputs`."""
    T = tyre_constants(t)

    def f(Rc: tuple, c: tuple, vl: tuple, h: float, n: tuple, u_x: float, u_y: float,
          h_step: float = 0.0) -> tuple[TyreOutputs, tuple[float, ...]]:
        res, wrench = np.zeros(N_RESULTS), np.zeros(6)
        wheel_frame(T, np.array((*Rc, *c), dtype=float), np.array(vl, dtype=float),
                    np.array((h, *n), dtype=float), float(u_x), float(u_y), float(h_step),
                    res, wrench, math.nan, math.nan)
        return TyreOutputs(res), tuple(wrench.tolist())

    return f
