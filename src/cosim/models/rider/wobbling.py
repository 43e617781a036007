"""Wobbling-mass force law (eq. 1 of the source paper), vectorised over all segments.

Each soft-tissue body is attached to its bone by a 6-DOF (free-flyer) joint placed at the
bone's centre of mass. With dr the wobbler translation in the bone frame, v its velocity
in the bone frame, th its rotation vector and w its angular velocity (wobbler frame, equal
to the bone frame to first order), the restoring force and torque on the wobbler are

    F = -A_c (Cnl |dr|^Se_ct sgn(dr) + C dr) - A_c (Dnl |v|^Se_dt sgn(v) + D v)
    T = -A_c (Cnl_r |th|^Se_cr sgn(th) + C_r th) - A_c (Dnl_r |w|^Se_dr sgn(w) + D_r w)

per axis (sign-preserving powers), and the opposite acts on the bone. Linearised
(Cnl = Dnl = 0), each axis is a mass-spring-damper of frequency sqrt(A_c C / m_w) / 2pi
and damping ratio A_c D / (2 sqrt(A_c C m_w)).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from cosim.models.rider.params import WobbleSpec


@dataclass(frozen=True)
class WobbleLaw:
    """Parameters of n wobbling masses, (n, 3) arrays per axis (x, y, z) of the bone frame.

    Translational: A_c (m^2) times C (N/m^3), Cnl (N/m^(2+Se)), D (N s/m^3), Dnl; the
    products A_c*C etc. are stored (``k_*``). Rotational (``kr_*``) alike in N m/rad.
    """

    k_c: np.ndarray
    k_cnl: np.ndarray
    k_d: np.ndarray
    k_dnl: np.ndarray
    kr_c: np.ndarray
    kr_cnl: np.ndarray
    kr_d: np.ndarray
    kr_dnl: np.ndarray
    se_ct: float
    se_dt: float
    se_cr: float
    se_dr: float
    area: np.ndarray  #: (n,) A_c in m^2, for reporting
    mass6: np.ndarray  #: (n, 6) the wobbling parts' masses (kg) and inertias (kg m^2)

    def __post_init__(self) -> None:
        # stacked (n, 6) [translation, rotation] copies for the fast path
        for name, a, b in (
            ("c6", self.k_c, self.kr_c),
            ("cnl6", self.k_cnl, self.kr_cnl),
            ("d6", self.k_d, self.kr_d),
            ("dnl6", self.k_dnl, self.kr_dnl),
        ):
            object.__setattr__(self, name, np.hstack((a, b)))  # fmt: skip

    @staticmethod
    def from_specs(
        specs: Sequence[WobbleSpec],
        masses: np.ndarray,
        inertias: np.ndarray,
        lengths: np.ndarray,
        density: float,
        exponents: dict[str, float],
        nl_ref: dict[str, float],
    ) -> WobbleLaw:
        """Law parameters from target frequencies and damping ratios.

        ``masses`` (n,) and ``inertias`` (n, 3) are the wobbling parts' own (kg, kg m^2),
        ``lengths`` (n,) and the segment masses fix A_c = m_seg / (density L).
        """
        f = np.array([s.f for s in specs])
        zeta = np.array([s.zeta for s in specs])
        frac = np.array([s.fraction for s in specs])
        om = 2.0 * math.pi * f
        area = masses / np.maximum(frac, 1e-12) / (density * lengths)
        m3 = masses[:, None] * np.ones(3)
        k_c = m3 * (om**2)[:, None]
        k_d = 2.0 * zeta[:, None] * m3 * om[:, None]
        kr_c = inertias * (om**2)[:, None]
        kr_d = 2.0 * zeta[:, None] * inertias * om[:, None]
        e = exponents
        x, v, th, w = nl_ref["x_nl"], nl_ref["v_nl"], nl_ref["theta_nl"], nl_ref["omega_nl"]
        return WobbleLaw(
            k_c=k_c,
            k_cnl=k_c * x ** (1.0 - e["Se_ct"]),
            k_d=k_d,
            k_dnl=k_d * v ** (1.0 - e["Se_dt"]),
            kr_c=kr_c,
            kr_cnl=kr_c * th ** (1.0 - e["Se_cr"]),
            kr_d=kr_d,
            kr_dnl=kr_d * w ** (1.0 - e["Se_dr"]),
            se_ct=e["Se_ct"],
            se_dt=e["Se_dt"],
            se_cr=e["Se_cr"],
            se_dr=e["Se_dr"],
            area=area,
            mass6=np.hstack((m3, inertias)),
        )


def spow(x: np.ndarray, e: float) -> np.ndarray:
    """Sign-preserving power sgn(x) |x|^e (fast paths for e = 1, 2, 3)."""
    if e == 3.0:
        return x * x * x
    if e == 2.0:
        return x * np.abs(x)
    if e == 1.0:
        return x
    return np.copysign(np.abs(x) ** e, x)


def wobble_law(
    law: WobbleLaw, dr: np.ndarray, vb: np.ndarray, th: np.ndarray, w: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 1 for n wobblers: restoring force (n, 3) on the wobbler in the bone frame and
    torque (n, 3) about its axes, from the translation dr (m) and velocity vb (m/s) in
    the bone frame, rotation vector th (rad) and angular velocity w (rad/s)."""
    if law.se_ct == law.se_cr and law.se_dt == law.se_dr:  # one pass over (n, 6)
        g = wobble_law6(law, np.hstack((dr, th)), np.hstack((vb, w)))
        return -g[:, :3], -g[:, 3:]
    f = (
        law.k_cnl * spow(dr, law.se_ct) + law.k_c * dr
        + law.k_dnl * spow(vb, law.se_dt) + law.k_d * vb
    )  # fmt: skip
    t = (
        law.kr_cnl * spow(th, law.se_cr) + law.kr_c * th
        + law.kr_dnl * spow(w, law.se_dr) + law.kr_d * w
    )  # fmt: skip
    return -f, -t


def wobble_law6(law: WobbleLaw, X: np.ndarray, V: np.ndarray) -> np.ndarray:
    """Eq. 1 on stacked (n, 6) [translation, rotation] displacements X and rates V; returns
    the elastic + dissipative force/torque (n, 6) (the restoring force is its negative).
    Requires Se_ct = Se_cr and Se_dt = Se_dr (checked by ``wobble_law``)."""
    if law.se_ct == 3.0 and law.se_dt == 2.0:  # the default exponents, factored
        return X * (law.c6 + law.cnl6 * (X * X)) + V * (law.d6 + law.dnl6 * np.abs(V))
    return law.c6 * X + law.cnl6 * spow(X, law.se_ct) + law.d6 * V + law.dnl6 * spow(V, law.se_dt)
