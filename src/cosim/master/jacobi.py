"""Jacobi: every FMU due at a communication point steps from it with that point's inputs."""

from __future__ import annotations

from cosim.master.base import Algorithm
from cosim.master.coupling import Coupling, Node


class Jacobi(Algorithm):
    """Set the inputs of every due FMU, step them all, then read their outputs.

    This is libcosim's fixed-step algorithm: outputs of a step are available to
    other FMUs only from the next communication point on. An FMU with step multiple
    m steps at every m-th base step and publishes its outputs when its step ends.
    """

    def setup(self, nodes: list[Node], coupling: Coupling, start: float, step: float) -> None:
        super().setup(nodes, coupling, start, step)
        # one rate, no extrapolation, numeric values only (every ride): the step's
        # transfers as flat lists of the prepared calls, in the order of the general path
        self._flat = None
        if self.single_rate and not coupling.keep_history and all(
                len(nd.put_numeric) == len(nd.inputs) and len(nd.get_numeric) == len(nd.outputs)
                for nd in nodes):
            self._flat = ([p for nd in nodes for p in nd.put_numeric],
                          [nd.fmu.do_step for nd in nodes],
                          [g for nd in nodes for g in nd.get_numeric])

    def do_step(self, n: int) -> int:
        if self._flat is not None:
            return self._do_flat_step(n)
        t, coupling, nodes = self.time(n), self.coupling, self.nodes
        due = nodes if self.single_rate else [nd for nd in nodes if n % nd.multiple == 0]
        for node in due:
            coupling.write_inputs(node, t, node.multiple * self.step)
        for node in due:
            node.fmu.do_step(t, node.multiple * self.step)
        t_next = self.time(n + 1)
        for node in nodes if self.single_rate else [nd for nd in nodes
                                                    if (n + 1) % nd.multiple == 0]:
            coupling.read_outputs(node, t_next)
        self.refresh(n + 1)
        return 1

    def _do_flat_step(self, n: int) -> int:
        """:meth:`do_step` of a single-rate system without extrapolation or strings."""
        puts, steps, gets = self._flat
        t, h = self.start + n * self.step, self.step
        coupling = self.coupling
        coupling.values["Real"].take(coupling.real_gather, out=coupling.real_inputs)
        for array, gather, vector, put in puts:
            if vector is not None:  # Integer, Boolean (the Real inputs are gathered above)
                vector.take(gather, out=array)
            put()
        for do_step in steps:
            do_step(t, h)
        for get in gets:
            get()
        t_next = self.start + (n + 1) * self.step
        for node in self.nodes:
            node.t_last = t_next
        return 1
