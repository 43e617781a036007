"""Energy balance of power bonds: how much energy the coupling at a port created.

At a mechanical port one side outputs the flows (velocity ``v_*``, angular velocity
``w_*``) and the other the efforts (force ``F_*``, torque ``T_*``). Each side holds
the other's output over a communication step [t_n, t_n+1], so the two sides see
different power: the effort side's inputs are the flows v_n, the flow side's inputs
are the efforts F_n. With trapezoidal integration of each side's own output,

    E_flow side   = sum_n F_n . (v_n + v_n+1) / 2 * h    (energy the flow side receives)
    E_effort side = sum_n (F_n + F_n+1) / 2 . v_n * h    (energy the effort side delivers)

and the residual E_flow - E_effort = sum_n h/2 (F_n . v_n+1 - F_n+1 . v_n) is the energy
the coupling itself created (positive) or destroyed. It vanishes as the step shrinks.
``exchanged`` is sum |F . v| h, the energy that crossed the port either way.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cosim.master.coupling import Coupling
from cosim.system import PortBond

PAIRS = {"F": "v", "T": "w"}


@dataclass
class BondMonitor:
    """One bond's effort and flow slots in ``Coupling.values["Real"]`` and its energies (J)
    accumulated at every communication point (by a :class:`BondBank`)."""

    name: str
    effort: np.ndarray  # indices of F/T in Coupling.values["Real"]
    flow: np.ndarray  # indices of the matching v/w
    residual: float = 0.0
    exchanged: float = 0.0
    net: float = 0.0  # energy delivered into the flow side (J)

    @classmethod
    def for_bond(cls, bond: PortBond, coupling: Coupling) -> BondMonitor | None:
        efforts, flows = [], []
        members = {lk.output.name.rpartition(".")[2]: lk for lk in bond.links}
        for member, link in members.items():
            kind, _, axis = member.partition("_")
            if kind in PAIRS and f"{PAIRS[kind]}_{axis}" in members:
                flow_link = members[f"{PAIRS[kind]}_{axis}"]
                efforts.append(coupling.index[(link.source, link.output.name)][1])
                flows.append(coupling.index[(flow_link.source, flow_link.output.name)][1])
        if not efforts:
            return None
        return cls(f"{bond.a}.{bond.a_port}<->{bond.b}.{bond.b_port}",
                   np.array(efforts, dtype=np.intp), np.array(flows, dtype=np.intp))

    def summary(self) -> dict[str, float]:
        fraction = abs(self.residual) / self.exchanged if self.exchanged > 0 else 0.0
        return {"residual_J": float(self.residual), "exchanged_J": float(self.exchanged),
                "net_J": float(self.net), "residual_fraction": float(fraction)}


class BondBank:
    """The energy balance of many bonds of one size (effort-flow pairs) in a few numpy
    operations per communication point.

    The dot products are sums in component order (the left to right sum a BLAS ``ddot``
    of a few components gives), so every bond's energies are those of its own
    ``F_n . v_n+1`` etc. evaluated one bond at a time."""

    def __init__(self, monitors: list[BondMonitor]):
        self.monitors = monitors
        m, n = len(monitors), monitors[0].effort.size
        if any(mon.effort.size != n for mon in monitors):
            raise ValueError("a bond bank holds bonds of one size")
        # gather[kind, bond, component]: kind 0 the efforts, 1 the flows
        self._gather = np.array([[mon.effort for mon in monitors],
                                 [mon.flow for mon in monitors]], dtype=np.intp)
        self._points = np.zeros((2, 2, m, n))  # [slot, kind, bond, component]
        self._products = np.empty((2, 2, m, n))  # [effort slot, flow slot, bond, comp.]
        self._dots = np.empty((2, 2, m))
        self._tmp = np.empty(m)
        self._power = np.empty(m)
        self.residual = np.zeros(m)
        self.exchanged = np.zeros(m)
        self.net = np.zeros(m)
        self._new = 0  # the slot the next point goes into
        self._seen = False

    def observe(self, values: np.ndarray, step: float) -> None:
        """Take the communication point of ``values`` (the coupling's Real vector);
        ``step`` (s) since the previous one."""
        new = self._new
        points = self._points
        np.take(values, self._gather, out=points[new])
        self._new = 1 - new
        if not self._seen:
            self._seen = True
            return
        old = 1 - new
        # every effort slot times every flow slot: products[i, j] = F_i * v_j
        prod = np.multiply(points[:, 0, None], points[None, :, 1], out=self._products)
        dots = np.add(0.0, prod[..., 0], out=self._dots)
        for k in range(1, prod.shape[-1]):
            np.add(dots, prod[..., k], out=dots)
        tmp, p = self._tmp, self._power
        # residual += h/2 (F0 . v - F . v0); p = (F0 . v0 + F . v) / 2
        np.subtract(dots[old, new], dots[new, old], out=tmp)
        np.multiply(0.5 * step, tmp, out=tmp)
        np.add(self.residual, tmp, out=self.residual)
        np.add(dots[old, old], dots[new, new], out=p)
        np.multiply(0.5, p, out=p)
        np.multiply(p, step, out=tmp)
        np.add(self.net, tmp, out=self.net)
        np.abs(p, out=p)
        np.multiply(p, step, out=p)
        np.add(self.exchanged, p, out=self.exchanged)

    def publish(self) -> None:
        """Copy the accumulated energies into the monitors (floats)."""
        for mon, r, x, e in zip(self.monitors, self.residual.tolist(), self.exchanged.tolist(),
                                self.net.tolist(), strict=True):
            mon.residual, mon.exchanged, mon.net = r, x, e


def bond_banks(monitors: list[BondMonitor]) -> list[BondBank]:
    """The monitors in one bank per size."""
    sizes: dict[int, list[BondMonitor]] = {}
    for mon in monitors:
        sizes.setdefault(mon.effort.size, []).append(mon)
    return [BondBank(group) for group in sizes.values()]
