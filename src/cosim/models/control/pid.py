"""Discrete PID controller with derivative filter, output limits and anti-windup.

Parallel form, sampled every ``dt`` s (the communication step):

    u_k = kp e_k + I_k + D_k,            u = clip(u_k, u_min, u_max)
    I_k = I_{k-1} + ki e_k dt            (backward Euler)
    D_k = (tf D_{k-1} + kd (e_k - e_{k-1})) / (tf + dt)
                                         (kd s / (tf s + 1), backward Euler; tf = 0: plain
                                          difference; no kick on the first sample)

or D_k = kd * rate when the caller supplies the error rate (e.g. minus a measured roll
rate), which avoids differentiating a sampled signal.

Anti-windup (Astrom & Hagglund, "Advanced PID Control", 2006, section 3.5):

- back-calculation with tracking time ``tt`` (s): I_k += (u - u_k) min(1, dt / tt)
  after saturation, so that the integrator is bled towards the value that keeps the
  unsaturated output at the limit;
- ``tt = None``: conditional integration (clamping): the integrator is not advanced
  while the output is saturated and the error drives it further into saturation.

The update is a compiled kernel (:func:`pid_update`) on a loop's gains and state arrays
(``G_*``, ``X_*``), so that a cascade of loops (:mod:`.rider`) runs in one compiled call.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cosim.models.mbs.jit import njit

__all__ = ["PIDGains", "PID", "pid_update"]

#: a loop's gains array: kp, ki, kd, tf (s), u_min, u_max, tt (s; 0: clamping)
G_KP, G_KI, G_KD, G_TF, G_U_MIN, G_U_MAX, G_TT = range(7)
N_GAINS = 7
#: a loop's state array: integral, filtered derivative, last error, whether there is a
#: last error (1.0), the unsaturated output of the last update, whether it saturated
X_INTEGRAL, X_D_STATE, X_E_LAST, X_HAS_LAST, X_U_UNSAT, X_SATURATED = range(6)
N_STATE = 6


@dataclass(frozen=True)
class PIDGains:
    """Gains and limits of one loop: ``kp`` (u per e), ``ki`` (u per e s), ``kd``
    (u s per e), ``tf`` (s, derivative filter time constant), ``u_min, u_max`` (u),
    ``tt`` (s, back-calculation tracking time; None for clamping)."""

    kp: float = 0.0
    ki: float = 0.0
    kd: float = 0.0
    tf: float = 0.0
    u_min: float = -math.inf
    u_max: float = math.inf
    tt: float | None = None

    def __post_init__(self) -> None:
        if self.u_min > self.u_max:
            raise ValueError(f"PID u_min {self.u_min} > u_max {self.u_max}")
        if self.tf < 0.0:
            raise ValueError(f"PID derivative filter tf must be >= 0 s, got {self.tf}")
        if self.tt is not None and not self.tt > 0.0:
            raise ValueError(f"PID tracking time tt must be > 0 s or None, got {self.tt}")


def gains_array(g: PIDGains) -> np.ndarray:
    """The gains of ``g`` as :func:`pid_update` reads them (``G_*``)."""
    return np.array([g.kp, g.ki, g.kd, g.tf, g.u_min, g.u_max,
                     0.0 if g.tt is None else g.tt])


@njit
def pid_update(g: np.ndarray, x: np.ndarray, error: float, dt: float, rate: float,
               has_rate: bool) -> float:
    """One update of the loop with gains ``g`` and state ``x`` (updated in place) for
    ``error`` over a step ``dt`` (s); with ``has_rate``, ``rate`` (e/s) replaces the
    differenced error in the D term. Returns the saturated output (u)."""
    integral = x[X_INTEGRAL] + g[G_KI] * error * dt
    if has_rate:
        d = g[G_KD] * rate
    elif x[X_HAS_LAST] == 0.0:
        d = 0.0
    else:
        d = (g[G_TF] * x[X_D_STATE] + g[G_KD] * (error - x[X_E_LAST])) / (g[G_TF] + dt)
    x[X_D_STATE] = d
    x[X_E_LAST] = error
    x[X_HAS_LAST] = 1.0
    u = g[G_KP] * error + integral + d
    x[X_U_UNSAT] = u
    u_max, u_min = g[G_U_MAX], g[G_U_MIN]
    if u > u_max:
        u_sat = u_max
    elif u < u_min:
        u_sat = u_min
    else:
        u_sat = u
    saturated = u_sat != u
    x[X_SATURATED] = 1.0 if saturated else 0.0
    if saturated:
        if g[G_TT] == 0.0:
            # clamping: keep the old integral if the error pushes further out
            if (u > u_max and error > 0.0) or (u < u_min and error < 0.0):
                integral = x[X_INTEGRAL]
        else:
            integral += (u_sat - u) * min(1.0, dt / g[G_TT])
    x[X_INTEGRAL] = integral
    return u_sat


class PID:
    """One PID loop (state: integral, filtered derivative, last error), on its gains and
    state arrays (``arrays``: (gains, state) views to use, e.g. rows of a cascade's
    tables; default: its own)."""

    __slots__ = ("gains", "g", "x")

    def __init__(self, gains: PIDGains, integral: float = 0.0,
                 arrays: tuple[np.ndarray, np.ndarray] | None = None):
        self.gains = gains
        self.g, self.x = arrays if arrays is not None else (np.empty(N_GAINS),
                                                            np.empty(N_STATE))
        self.g[:] = gains_array(gains)
        self.x[:] = 0.0
        self.x[X_INTEGRAL] = integral

    @property
    def integral(self) -> float:
        """The integrator's state (u)."""
        return float(self.x[X_INTEGRAL])

    @property
    def u_unsat(self) -> float:
        """The output of the last update before the limits (u)."""
        return float(self.x[X_U_UNSAT])

    @property
    def saturated(self) -> bool:
        """Whether the last update's output was limited."""
        return bool(self.x[X_SATURATED])

    def reset(self, integral: float = 0.0) -> None:
        """Clear the state; ``integral`` (u) preloads the integrator (bumpless start)."""
        self.x[X_INTEGRAL] = integral
        self.x[X_D_STATE] = 0.0
        self.x[X_HAS_LAST] = 0.0

    def get_state(self) -> list[float | None]:
        x = self.x.tolist()
        return [x[X_INTEGRAL], x[X_D_STATE], x[X_E_LAST] if x[X_HAS_LAST] else None]

    def set_state(self, state: list[float | None]) -> None:
        self.x[X_INTEGRAL], self.x[X_D_STATE] = state[0], state[1]
        self.x[X_HAS_LAST] = 0.0 if state[2] is None else 1.0
        self.x[X_E_LAST] = 0.0 if state[2] is None else state[2]

    def update(self, error: float, dt: float, rate: float | None = None) -> float:
        """Output for ``error`` over a step ``dt`` (s); ``rate`` (e/s) replaces the
        differenced error in the D term when given."""
        return pid_update(self.g, self.x, error, dt, 0.0 if rate is None else rate,
                          rate is not None)
