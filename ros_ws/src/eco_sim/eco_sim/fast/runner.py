"""Runs a simulator's steps in the compiled kernel, on the simulator's own contexts.

:class:`FastRunner` packs the parameters once (when the simulator is built) and, at each
``advance``, the context's signals, states, modes and source states into arrays, runs the kernel,
and writes the results back: states as tuples of floats, modes as the blocks' own mode values
(``DrivetrainMode``, ``TyreState``, ...), events as :class:`~eco_sim.framework.context.EventRecord`.
So the context after a compiled ``advance`` is the one the Python path leaves.
"""

from __future__ import annotations

import numpy as np

from eco_sim.errors import SimulationError
from eco_sim.framework.block import DynamicBlock
from eco_sim.framework.context import EventRecord
from eco_sim.fast import kernel as K
from eco_sim.fast.layouts import pack_mode, pack_params, pack_source, spec_of, unpack_mode

EVENT_BUFFER = 4096


class FastRunner:
    """The kernel of one simulator (its diagram, step and parameters)."""

    def __init__(self, sim):
        self.sim = sim
        diagram = sim.diagram
        self.source = K.generate_source(diagram)
        self.module = K.load_kernel(self.source)
        P: list[float] = []
        offsets = []
        for w in diagram.wirings:
            offsets.append(len(P))
            pack_params(w.block, P)
        self.P = np.array(P if P else [0.0], dtype=np.float64)
        self.O = np.array(offsets, dtype=np.int64)
        mod = self.module
        self.n_out = mod.N_OUT
        self.dynamic = [(w.index, w.block, len(w.block.state_names), spec_of(w.block).n_mode,
                         mod.X_AT[w.index], mod.M_AT[w.index]) for w in diagram.dynamic_wirings]
        self.sources = [(w.index, w.block, mod.Q_AT[w.index]) for w in diagram.source_wirings
                        if w.index in mod.Q_AT]
        self.X = np.zeros(max(mod.N_X, 1))
        self.M = np.zeros(max(mod.N_M, 1))
        self.Q = np.zeros(max(mod.N_Q, 1))
        self.S = np.zeros(max(self.n_out, 1))
        n_w = sum(len(b.witnesses) for _, b, *_ in self.dynamic)
        self.E = np.zeros((EVENT_BUFFER, 3 + mod.MAX_MODE))
        self.stop_events = EVENT_BUFFER - 1 - K.MAX_EVENTS_PER_SUBSTEP * max(1, n_w) * sim.substeps
        self.witness_names = {w.index: [wit.name for wit in w.block.witnesses]
                              for w in diagram.dynamic_wirings}
        self.compile_s = K.first_call_seconds(mod, self._args(0, 0))

    def _args(self, t_ns: int, n_steps: int):
        sim = self.sim
        return (self.P, self.O, self.X, self.M, self.S, self.Q, self.E, int(t_ns), int(n_steps),
                int(sim.substeps), int(sim.substep_ns), int(sim.event_tolerance_ns),
                int(self.stop_events))

    def _pack(self, ctx) -> None:
        self.S[:self.n_out] = ctx.signals[:self.n_out]
        X, M, Q = self.X, self.M, self.Q
        for k, b, n, nm, xa, ma in self.dynamic:
            if n:
                X[xa:xa + n] = ctx.states[k]
            if nm:
                M[ma:ma + nm] = pack_mode(b, ctx.modes[k])
        for k, b, qa in self.sources:
            v = pack_source(b, ctx.states[k])
            Q[qa:qa + len(v)] = v

    def _unpack(self, ctx) -> None:
        ctx.signals[:self.n_out] = self.S[:self.n_out].tolist()
        X, M = self.X.tolist(), self.M.tolist()
        for k, b, n, nm, xa, ma in self.dynamic:
            if n:
                ctx.states[k] = tuple(X[xa:xa + n])
            if nm:
                new = unpack_mode(b, M[ma:ma + nm])
                if new != ctx.modes[k]:
                    ctx.modes[k] = new

    def _events(self, ctx, nev: int) -> None:
        blocks = self.sim.diagram.blocks
        for row in self.E[:nev].tolist():
            k = int(row[1])
            b = blocks[k]
            nm = spec_of(b).n_mode
            ctx.events.append(EventRecord(int(row[0]), b.name, self.witness_names[k][int(row[2])],
                                          unpack_mode(b, row[3:3 + nm])))

    def advance(self, ctx, n_steps: int) -> None:
        """``n_steps`` whole steps of ``ctx`` in the kernel (reports are the simulator's)."""
        if n_steps <= 0:
            return
        self._pack(ctx)
        kernel = self.module.kernel
        left = int(n_steps)
        while left > 0:
            done, t_ns, nev, status = kernel(*self._args(ctx.time_ns, left))
            self._events(ctx, min(nev, EVENT_BUFFER))
            ctx.time_ns = int(t_ns)
            ctx.step += int(done)
            left -= int(done)
            if status:
                self._unpack(ctx)
                if status == 1:       # names the block whose state is not finite
                    self.sim._raise_non_finite(ctx, ctx.time_ns)
                    raise SimulationError("state is not finite", time_ns=ctx.time_ns,
                                          block="(compiled kernel)", state=None)
                raise SimulationError(f"more than {K.MAX_EVENTS_PER_SUBSTEP} events in one "
                                      "sub-step (chattering witness?)", time_ns=ctx.time_ns,
                                      block="(compiled kernel)", state=None)
        self._unpack(ctx)
