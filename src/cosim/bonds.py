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
    """The energy balance of many bonds of one size (effort-flow pairs): per
    communication point one gather of their efforts and flows and one batched matrix
    product for the four dot products of every bond, then a few float operations each.

    numpy evaluates each of those small dot products as a ``ddot`` (a sum in component
    order), so every bond's energies are bit for bit those of its own ``F_n . v_n+1``
    etc. evaluated one bond at a time."""

    def __init__(self, monitors: list[BondMonitor]):
        self.monitors = monitors
        m, n = len(monitors), monitors[0].effort.size
        if any(mon.effort.size != n for mon in monitors):
            raise ValueError("a bond bank holds bonds of one size")
        # gather[kind, bond, component]: kind 0 the efforts, 1 the flows
        self._gather = np.array([[mon.effort for mon in monitors],
                                 [mon.flow for mon in monitors]], dtype=np.intp)
        self._points = points = np.zeros((2, 2, m, n))  # [slot, kind, bond, component]
        # dots[i, j, bond] = F(slot i) . v(slot j), as (1 x n) @ (n x 1) products
        self._f = points[:, 0, :, None, :][:, None]  # (2, 1, m, 1, n)
        self._v = points[:, 1, :, :, None][None]  # (1, 2, m, n, 1)
        self._dots = np.empty((2, 2, m, 1, 1))
        self._flat = self._dots.reshape(4 * m)
        self.m = m
        self.residual = [0.0] * m
        self.exchanged = [0.0] * m
        self.net = [0.0] * m
        self._new = 0  # the slot the next point goes into
        self._seen = False

    def observe(self, values: np.ndarray, step: float) -> None:
        """Take the communication point of ``values`` (the coupling's Real vector);
        ``step`` (s) since the previous one."""
        new = self._new
        np.take(values, self._gather, out=self._points[new])
        self._new = 1 - new
        if not self._seen:
            self._seen = True
            return
        np.matmul(self._f, self._v, out=self._dots)
        d, m = self._flat.tolist(), self.m
        old = 1 - new
        f0_v, f_v0 = (d[k * m:(k + 1) * m] for k in (2 * old + new, 2 * new + old))
        f0_v0, f_v = (d[k * m:(k + 1) * m] for k in (3 * old, 3 * new))
        half_h = 0.5 * step
        residual, net, exchanged = self.residual, self.net, self.exchanged
        for i in range(m):
            # residual += h/2 (F0 . v - F . v0); p = (F0 . v0 + F . v) / 2
            residual[i] += half_h * (f0_v[i] - f_v0[i])
            p = 0.5 * (f0_v0[i] + f_v[i])
            net[i] += p * step
            exchanged[i] += abs(p) * step

    def publish(self) -> None:
        """Copy the accumulated energies into the monitors."""
        for mon, r, x, e in zip(self.monitors, self.residual, self.exchanged, self.net,
                                strict=True):
            mon.residual, mon.exchanged, mon.net = r, x, e


def bond_banks(monitors: list[BondMonitor]) -> list[BondBank]:
    """The monitors in one bank per size."""
    sizes: dict[int, list[BondMonitor]] = {}
    for mon in monitors:
        sizes.setdefault(mon.effort.size, []).append(mon)
    return [BondBank(group) for group in sizes.values()]
