"""Scalar force elements on plain floats; the force law compiled for the kernels.

Sign conventions: a *travel* ``s`` (m or rad) is positive in compression; the element
returns the force (N or N m) that resists compression, positive when pushing the two
ends apart, and its stored energy (J).
"""

from __future__ import annotations

from dataclasses import dataclass

from cosim.models.mbs.jit import njit


@njit
def spring_damper_force(k: float, c: float, preload: float, s_max: float, k_stop: float,
                        c_stop: float, s: float, sdot: float) -> float:
    """Force (N) of a :class:`SpringDamper` with these attributes pushing its ends apart
    at travel ``s`` (m) and rate ``sdot`` (m/s) (compiled: the kernels call it, and so
    does :meth:`SpringDamper.force`)."""
    f = preload + k * s + c * sdot
    if s < 0.0:
        f += k_stop * s + c_stop * sdot
    elif s > s_max:
        f += k_stop * (s - s_max) + c_stop * sdot
    return f


@njit
def spring_damper_energy(k: float, preload: float, s_max: float, k_stop: float,
                         s: float) -> float:
    """Elastic energy (J) of a :class:`SpringDamper` with these attributes at travel
    ``s`` (m), zero at s = 0 (compiled: the kernels call it, and so does
    :meth:`SpringDamper.energy`)."""
    e = preload * s + 0.5 * k * s * s
    if s < 0.0:
        e += 0.5 * k_stop * s * s
    elif s > s_max:
        d = s - s_max
        e += 0.5 * k_stop * d * d
    return e


@dataclass(frozen=True)
class SpringDamper:
    """Linear spring-damper with preload and end stops.

    Force in compression ``F = preload + k s + c sdot`` for ``0 <= s <= s_max``; beyond
    either end a stiff linear stop spring ``k_stop`` (and damping ``c_stop``) adds on.

    Attributes: ``k`` (N/m), ``c`` (N s/m), ``preload`` (N, at s = 0), ``s_max`` (m,
    full compression), ``k_stop`` (N/m), ``c_stop`` (N s/m).
    """

    k: float
    c: float
    preload: float
    s_max: float
    k_stop: float
    c_stop: float = 0.0

    def force(self, s: float, sdot: float) -> float:
        """Force (N) pushing the ends apart at travel ``s`` (m) and rate ``sdot`` (m/s)."""
        return spring_damper_force(self.k, self.c, self.preload, self.s_max, self.k_stop,
                                   self.c_stop, float(s), float(sdot))

    def constants(self) -> tuple[float, float, float, float, float, float]:
        """(k, c, preload, s_max, k_stop, c_stop): the first arguments of
        :func:`spring_damper_force`, for packing into a kernel's constants."""
        return self.k, self.c, self.preload, self.s_max, self.k_stop, self.c_stop

    def energy(self, s: float) -> float:
        """Elastic energy (J) stored at travel ``s`` (m), zero at s = 0."""
        return spring_damper_energy(self.k, self.preload, self.s_max, self.k_stop, float(s))
