"""Simulator: initialisation (§6.3) and the fixed-step update (§6.4) of a diagram.

One step of length ``step_ns`` is ``substeps`` equal sub-steps of length ``h`` (integer
nanoseconds; ``step_ns`` must divide evenly). A sub-step from ``t_n`` to ``t_{n+1} = t_n + h``::

    for each dynamic block, with its inputs u_n read before anything moves (zero-order hold):
        mode, x_n  ← update_mode(t_n, x_n, u_n, mode)          # discrete update at step start
        x_{n+1}    ← RK4(f, x_n, u_n held, t_n → t_{n+1})     # eq 18, classical 4-stage RK4
        if a witness g(t, x, u_n) of the block changes sign on the step:
            locate the first crossing t* by bisection on integer ns (to event_tolerance_ns),
            x(t*) ← RK4 from t_n to t*;  mode, x ← handler(t*, x(t*));  record the event
            go on from t* to t_{n+1} in the new mode (further crossings likewise)
    t ← t_{n+1}
    outputs of dynamic blocks without feedthrough  y_{n+1} = g(t_{n+1}, x_{n+1})   # eq 19, D = 0
    outputs of source blocks                       y_{n+1} = y(t_{n+1}, x)         # eq 15
    function blocks (and feedthrough dynamic blocks) in sorted order  y = y(u_{n+1})  # eq 21
    sink blocks                                    x ← x(t_{n+1}, u_{n+1})          # eq 23

    when ``advance`` returns (after its last sub-step), and whenever every output is written:
    report ports (:mod:`.block`), displays last    r = report(t, x, u, mode)

Initialisation sets every state to its initial value, writes the outputs of sources and of dynamic
blocks from their initial state alone (the report's approximation: ``u`` is not used, and a block
without feedthrough receives ``u = None`` to make that explicit), then function blocks in order,
then sinks.

Everything is deterministic: the same diagram, context and inputs give bit-identical results.

For speed the simulator writes this algorithm out once per diagram as straight-line Python, with
every signal index filled in (``Simulator.source`` shows it), instead of looping over the blocks
at every sub-step, and copies the blocks' simple methods into it instead of calling them
(:mod:`eco_sim.framework.inlining`): the same operations in the same order, at about 0.4 of the
cost of the loop. Two rules keep that honest. What the generation reads — each block's methods
and witnesses, the attributes through which an inlined body reached another object's method (the
engine block's ``engine_map``), the module globals inlined bodies bound — is checked before the
step runs (:meth:`Simulator.check_unchanged`): a change raises
:class:`~eco_sim.errors.FrozenBlockError` instead of silently not applying. And while a trace
function is set (a debugger), the step with the blocks' own method calls runs instead, so a
breakpoint in a block stops there.
"""

from __future__ import annotations

import linecache
import math
import os
import sys
import weakref

from eco_sim.errors import FrozenBlockError, SimulationError
from eco_sim.framework.block import Block, DynamicBlock
from eco_sim.framework.context import Context, EventRecord
from eco_sim.framework.inlining import Inliner

_MAX_EVENTS_PER_SUBSTEP = 16
_MISSING = object()


def rk4_step(f, t_s: float, x: tuple, u, mode, h_s: float) -> tuple:
    """One classical Runge–Kutta step of ``ẋ = f(t, x, u, mode)`` with ``u`` held."""
    half = 0.5 * h_s
    n = len(x)
    if n == 2:  # the common case, written out
        x0, x1 = x
        a0, a1 = f(t_s, x, u, mode)
        b0, b1 = f(t_s + half, (x0 + half * a0, x1 + half * a1), u, mode)
        c0, c1 = f(t_s + half, (x0 + half * b0, x1 + half * b1), u, mode)
        d0, d1 = f(t_s + h_s, (x0 + h_s * c0, x1 + h_s * c1), u, mode)
        s = h_s / 6.0
        return (x0 + s * (a0 + 2.0 * b0 + 2.0 * c0 + d0), x1 + s * (a1 + 2.0 * b1 + 2.0 * c1 + d1))
    if n == 1:
        (x0,) = x
        (a0,) = f(t_s, x, u, mode)
        (b0,) = f(t_s + half, (x0 + half * a0,), u, mode)
        (c0,) = f(t_s + half, (x0 + half * b0,), u, mode)
        (d0,) = f(t_s + h_s, (x0 + h_s * c0,), u, mode)
        return (x0 + h_s / 6.0 * (a0 + 2.0 * b0 + 2.0 * c0 + d0),)
    if n == 0:
        return x
    k1 = f(t_s, x, u, mode)
    k2 = f(t_s + half, tuple([xi + half * k for xi, k in zip(x, k1)]), u, mode)
    k3 = f(t_s + half, tuple([xi + half * k for xi, k in zip(x, k2)]), u, mode)
    k4 = f(t_s + h_s, tuple([xi + h_s * k for xi, k in zip(x, k3)]), u, mode)
    s = h_s / 6.0
    return tuple([xi + s * (a + 2.0 * b + 2.0 * c + d)
                  for xi, a, b, c, d in zip(x, k1, k2, k3, k4)])


def _crosses(g0: float, g1: float, direction: str) -> bool:
    if direction == "rising":
        return g0 < 0.0 <= g1
    if direction == "falling":
        return g0 > 0.0 >= g1
    return (g0 < 0.0 <= g1) or (g0 > 0.0 >= g1)


class Simulator:
    """Runs a :class:`~eco_sim.framework.diagram.Diagram` on contexts at a fixed step."""

    def __init__(self, diagram, step_ns: int, substeps: int = 1, event_tolerance_ns: int = 1,
                 inline: bool | None = None, engine: str = "python"):
        """``inline``: write the blocks' simple methods into the generated sub-step instead of
        calling them (:mod:`eco_sim.framework.inlining`; the same results, bit for bit). A
        debugger needs nothing: while a trace function is set (pdb, an IDE's debugger, coverage)
        the simulator runs the generated step with the calls, so a breakpoint in a block's method
        stops there. ``inline=False`` (or ``ECO_SIM_INLINE=0`` for every simulator of a process)
        keeps the calls always. Default (None): inlined unless ``ECO_SIM_INLINE=0``.

        ``engine``: ``"python"`` (the reference) or ``"numba"``, which runs :meth:`advance` in a
        kernel compiled from the same diagram (:mod:`eco_sim.fast`, the same numbers bit for bit).
        When the kernel cannot run the diagram (a block without a compiled form, numba missing)
        the Python path runs instead, with a warning that says why; :attr:`engine` tells which
        engine runs and :attr:`engine_note` why the requested one does not."""
        if not isinstance(step_ns, int) or isinstance(step_ns, bool) or step_ns <= 0:
            raise ValueError(f"step_ns must be a positive integer number of nanoseconds, got {step_ns!r}")
        if not isinstance(substeps, int) or substeps < 1 or step_ns % substeps:
            raise ValueError(f"substeps must be a positive integer dividing step_ns={step_ns}, "
                             f"got {substeps!r}")
        self.diagram = diagram
        self.step_ns = step_ns
        self.substeps = substeps
        self.substep_ns = step_ns // substeps
        self.event_tolerance_ns = max(1, int(event_tolerance_ns))
        if inline is None:
            inline = os.environ.get("ECO_SIM_INLINE", "1") != "0"
        self.inline = bool(inline)
        self._called = None             # the step with calls, generated when a debugger needs it
        fns, inliner = self._generate(self.inline)
        self.source = fns[0]
        self.inlined_calls = inliner.count
        self._write_outputs, self._write_reports, self._substep = fns[1:]
        self._built = fns
        # What the generated step read when it was built must stay so: each block's methods and
        # witnesses, the attributes through which an inlined body reached another object's
        # method (engine.engine_map.lookup), the module globals the inlined bodies bound.
        reads = []
        for w in diagram.wirings:
            b = w.block
            for name in ("output", "derivatives", "update_mode", "update", "report", "witnesses"):
                if hasattr(b, name):
                    reads.append((b, name, getattr(b, name)))
        self._watched = reads + inliner.bound_reads
        self._watched_globals = list(inliner.bound_globals)
        self._fast = None
        self.engine = "python"
        self.engine_note = ""
        if engine not in ("python", "numba"):
            raise ValueError(f"engine must be 'python' or 'numba', got {engine!r}")
        if engine == "numba":
            from eco_sim.fast import FastPathUnavailable, compile_runner
            try:
                self._fast = compile_runner(self)
                self.engine = "numba"
            except FastPathUnavailable as e:
                import warnings
                self.engine_note = f"the numba engine cannot run this diagram: {e}; running " \
                                   "the Python reference path"
                warnings.warn(self.engine_note, RuntimeWarning, stacklevel=2)

    def _generate(self, inline: bool):
        """Generate and compile the step: ((source, write_outputs, write_reports, substep),
        the inliner)."""
        diagram = self.diagram
        h_s = self.substep_ns * 1e-9
        namespace = {"isfinite": math.isfinite, "sim": self, "SimulationError": SimulationError,
                     "H_NS": self.substep_ns, "H_S": h_s, "H_HALF": 0.5 * h_s,
                     "H_SIXTH": h_s / 6.0}
        for w in diagram.wirings:
            namespace[f"B{w.index}"] = w.block
            if isinstance(w.block, DynamicBlock):
                namespace[f"F{w.index}"] = w.block.derivatives
                for j, wit in enumerate(w.block.witnesses):
                    namespace[f"W{w.index}_{j}_active"] = wit.active
                    namespace[f"W{w.index}_{j}"] = wit.function
                if w.block.witnesses:   # [mode, active_0, ...] for the last mode seen
                    namespace[f"ACT{w.index}"] = [object()] + [False] * len(w.block.witnesses)
        inliner = Inliner(namespace, enabled=inline)
        source = _generate_source(diagram, inliner)
        kind = "inlined" if inline else "calls"
        filename = f"<eco_sim step of {len(diagram.blocks)} blocks, {kind}, simulator {id(self):x}>"
        # in the line cache, so that a traceback through the generated code shows its lines
        # (for as long as this simulator lives)
        linecache.cache[filename] = (len(source), None, source.splitlines(True), filename)
        weakref.finalize(self, linecache.cache.pop, filename, None)
        exec(compile(source, filename, "exec"), namespace)
        return (source, namespace["write_outputs"],
                namespace["write_reports"] if diagram.report_wirings else None,
                namespace["substep"]), inliner

    def _prepare(self) -> None:
        """Before running the generated code: check that what it read is unchanged, and take the
        step with calls while a debugger (a trace function) is active."""
        self.check_unchanged()
        fns = self._built
        if self.inline and sys.gettrace() is not None:
            if self._called is None:
                self._called = self._generate(False)[0]
            fns = self._called
        if fns[3] is not self._substep:
            self._write_outputs, self._write_reports, self._substep = fns[1:]

    # -- initialisation (§6.3) ---------------------------------------------------------------
    def check_unchanged(self) -> None:
        """Raise :class:`FrozenBlockError` if what the generated step read when the simulator
        was built has changed since: a block's methods or witnesses, an attribute through which
        an inlined body reached another object's method (a block's ``engine_map``), a module
        global an inlined body bound. The step holds what it read then, so the change would not
        apply. Called before every run of the generated code: about 6 µs for the Table 3 car (66
        attributes, 55 globals), 1 % of a ROS step when eight steps run per publication."""
        for obj, name, value in self._watched:
            if getattr(obj, name, _MISSING) != value:     # a bound method: equal if the same
                what = f"block '{obj.name}'" if isinstance(obj, Block) else \
                    f"{type(obj).__name__} object"
                raise FrozenBlockError(
                    f"{what}: '{name}' changed after the simulator was built, which read it then "
                    "(its generated step holds it); build a new diagram and simulator instead")
        for module_dict, name, value in self._watched_globals:
            if module_dict.get(name, _MISSING) is not value:
                raise FrozenBlockError(
                    f"module global '{module_dict.get('__name__')}.{name}' changed after the "
                    f"simulator was built, which read it then; build a new simulator")

    def create_context(self, t0_ns: int = 0) -> Context:
        """A new context at ``t0_ns`` with every state initialised and every signal written."""
        self._prepare()
        ctx = Context(self.diagram)
        ctx.time_ns = int(t0_ns)
        for w in self.diagram.wirings:
            b = w.block
            if b.kind == "dynamic":
                ctx.states[w.index] = tuple(float(v) for v in b.initial_state())
                ctx.modes[w.index] = b.initial_mode()
            elif b.kind in ("source", "sink"):
                ctx.states[w.index] = b.initial_state()
        self._write_outputs(ctx)
        return ctx

    def reset(self, ctx: Context, t0_ns: int = 0) -> None:
        """Put ``ctx`` back to its initial condition, in place."""
        fresh = self.create_context(t0_ns)
        ctx.__dict__.update(fresh.__dict__)

    def refresh_outputs(self, ctx: Context) -> None:
        """Rewrite every output at ``ctx.time_ns`` from the current states.

        For a source state set from outside between steps (a driver's new pedal demand): the
        sources, function blocks and sinks then show the new value at once, and the next step's
        dynamic blocks hold it over their step, as if it had been there since the step began.
        """
        self._prepare()
        self._write_outputs(ctx)

    # -- update (§6.4) -----------------------------------------------------------------------
    def advance(self, ctx: Context, n_steps: int = 1) -> None:
        """Advance ``ctx`` by ``n_steps`` whole steps."""
        self._prepare()
        if self._fast is not None:
            self._fast.advance(ctx, n_steps)
            if self._write_reports is not None:
                self._write_reports(ctx)
            return
        substep = self._substep
        if self.substeps == 1:
            for _ in range(n_steps):
                substep(ctx)
                ctx.step += 1
        else:
            substeps = range(self.substeps)
            for _ in range(n_steps):
                for _ in substeps:
                    substep(ctx)
                ctx.step += 1
        if self._write_reports is not None:
            self._write_reports(ctx)

    def advance_to(self, ctx: Context, time_ns: int) -> None:
        """Advance to ``time_ns``, which must be on the step grid and not in the past."""
        delta = int(time_ns) - ctx.time_ns
        if delta < 0 or delta % self.step_ns:
            raise ValueError(f"cannot advance from {ctx.time_ns} ns to {time_ns} ns "
                             f"with a {self.step_ns} ns step")
        self.advance(ctx, delta // self.step_ns)

    def _raise_non_finite(self, ctx, time_ns: int) -> None:
        """The slow path of the sub-step's finiteness check: name the first block at fault.

        Returns without error if every state is finite (their sum overflowed, not one of them).
        """
        for w in self.diagram.dynamic_wirings:
            x = ctx.states[w.index]
            if x and not all(math.isfinite(v) for v in x):
                raise SimulationError("state is not finite", time_ns=time_ns, block=w.block.name,
                                      state=x)

    def _integrate_with_events(self, ctx, b, t_ns, h_ns, x, u, mode):
        f = b.derivatives
        tol = self.event_tolerance_ns
        remaining = h_ns
        for _ in range(_MAX_EVENTS_PER_SUBSTEP):
            t_s = t_ns * 1e-9
            x_end = rk4_step(f, t_s, x, u, mode, remaining * 1e-9)
            first = None
            for w in b.witnesses:
                if not w.active(mode):
                    continue
                g0 = w.function(t_s, x, u, mode)
                if not _crosses(g0, w.function((t_ns + remaining) * 1e-9, x_end, u, mode),
                                w.direction):
                    continue
                lo, hi = 0, remaining          # crossing in (lo, hi]
                while hi - lo > tol:
                    mid = (lo + hi) // 2
                    xm = rk4_step(f, t_s, x, u, mode, mid * 1e-9)
                    if _crosses(g0, w.function((t_ns + mid) * 1e-9, xm, u, mode), w.direction):
                        hi = mid
                    else:
                        lo = mid
                if first is None or hi < first[0]:
                    first = (hi, w)
            if first is None:
                return x_end, mode
            dt, w = first
            x_event = rk4_step(f, t_s, x, u, mode, dt * 1e-9)
            t_ns += dt
            remaining -= dt
            mode, x = w.handler(t_ns * 1e-9, x_event, u, mode)
            x = tuple(x)
            ctx.events.append(EventRecord(t_ns, b.name, w.name, mode))
            if remaining <= 0:
                return x, mode
        raise SimulationError(f"more than {_MAX_EVENTS_PER_SUBSTEP} events in one sub-step "
                              "(chattering witness?)", time_ns=t_ns, block=b.name, state=x)


def _generate_source(diagram, inliner: Inliner) -> str:
    """Python source of ``substep(ctx)`` and ``write_outputs(ctx)`` for one diagram.

    The update algorithm of the module docstring, unrolled over the diagram's blocks with every
    signal index written in: the same operations in the same order as a loop over the blocks would
    do, without the loop's per-block bookkeeping (which cost more than the physics). Read it as
    ``Simulator(...).source``; block ``k`` of ``diagram.blocks`` is ``Bk``. More savings, none of
    which changes a result:

    * the blocks' simple methods are written in rather than called (``inliner``,
      :mod:`eco_sim.framework.inlining`);
    * the outputs of eq 19-23 are written inside ``substep`` itself (the body of ``write_outputs``
      again), not by a call;
    * a witness's ``active(mode)`` is a pure function of the mode, and a mode is an immutable value
      that stays the same object while nothing changes, so ``ACTk = [mode, active_0, ...]`` keeps
      the answers for the last mode seen and they are asked again only when the object changes;
    * the states are checked for finiteness once per sub-step, on their sum (a non-finite state
      makes it non-finite); only then are the blocks looked at one by one to name the culprit.
    """
    def u_of(ins):
        return "(" + "".join(f"sig[{i}], " for i in ins) + ")"

    def store(outs, ref, method, args, indent="    "):
        target = "".join(f"sig[{i}], " for i in outs) if outs else "_"
        return inliner.call(ref, method, args, target, indent)

    outputs = []
    for w in diagram.dynamic_wirings:
        b, k = w.block, w.index
        if not b.direct_feedthrough and w.outputs:
            outputs += store(w.outputs, f"B{k}.output", b.output, ["t_s", f"st[{k}]", "None", f"md[{k}]"])
    for w in diagram.source_wirings:
        b, k = w.block, w.index
        outputs += store(w.outputs, f"B{k}.output", b.output, ["t_s", f"st[{k}]"])
    for w in diagram.sorted_wirings:
        b, k = w.block, w.index
        if isinstance(b, DynamicBlock):
            args = ["t_s", f"st[{k}]", u_of(w.inputs), f"md[{k}]"]
        else:
            args = [u_of(w.inputs)]
        outputs += store(w.outputs, f"B{k}.output", b.output, args)
    for w in diagram.sink_wirings:
        b, k = w.block, w.index
        outputs += inliner.call(f"B{k}.update", b.update, ["t_s", f"st[{k}]", u_of(w.inputs)],
                                f"st[{k}]", "    ")

    reports = []
    for w in diagram.report_wirings:
        b, k = w.block, w.index
        x, m = (f"st[{k}]", f"md[{k}]") if isinstance(b, DynamicBlock) else \
            (f"st[{k}]" if b.kind == "source" else "None", "None")
        target = "".join(f"sig[{i}], " for i in w.reports)
        reports.append(f"    {target} = B{k}.report(t_s, {x}, {u_of(w.inputs)}, {m})")

    out = ["def write_outputs(ctx):",
           "    t_s = ctx.time_ns * 1e-9",
           "    sig = ctx.signals; st = ctx.states; md = ctx.modes"] + outputs + reports
    out += ["", "", "def write_reports(ctx):",
            "    t_s = ctx.time_ns * 1e-9",
            "    sig = ctx.signals; st = ctx.states; md = ctx.modes"] + (reports or ["    pass"])
    out += ["", "", "def substep(ctx):",
            "    t0 = ctx.time_ns",
            "    t0_s = t0 * 1e-9",
            "    t1_s = (t0 + H_NS) * 1e-9",
            "    sig = ctx.signals; st = ctx.states; md = ctx.modes",
            "    # inputs of every dynamic block, read before any state moves (zero-order hold)"]
    for w in diagram.dynamic_wirings:
        out.append(f"    u{w.index} = {u_of(w.inputs)}")
    finite_terms = []
    for w in diagram.dynamic_wirings:
        b, k = w.block, w.index
        n = len(b.state_names)
        out.append(f"    # {b.name}: {type(b).__name__}")
        out.append(f"    x = st[{k}]; m = md[{k}]")
        if type(b).update_mode is not DynamicBlock.update_mode:
            out += inliner.call(f"B{k}.update_mode", b.update_mode, ["t0_s", "x", f"u{k}", "m"],
                                "m, x", "    ")
        if n:
            out += _rk4_lines(k, n, b, inliner)
        else:
            out.append("    xn = x")
        if b.witnesses:
            # Sign change of a witness over the step: locate it (the slow path, rare).
            out += [f"    if m is not ACT{k}[0]:",
                    f"        ACT{k}[:] = (m, " + "".join(f"W{k}_{j}_active(m), "
                                                         for j in range(len(b.witnesses))) + ")",
                    "    event = False"]
            for j, wit in enumerate(b.witnesses):
                cond = {"rising": "g0 < 0.0 <= g1", "falling": "g0 > 0.0 >= g1",
                        "both": "(g0 < 0.0 <= g1) or (g0 > 0.0 >= g1)"}[wit.direction]
                guard = "if" if j == 0 else "if not event and"
                out.append(f"    {guard} ACT{k}[{j + 1}]:")
                out += inliner.call(f"W{k}_{j}", wit.function, ["t0_s", "x", f"u{k}", "m"], "g0",
                                    "        ")
                out += inliner.call(f"W{k}_{j}", wit.function, ["t1_s", "xn", f"u{k}", "m"], "g1",
                                    "        ")
                out.append(f"        event = {cond}")
            out += ["    if event:",
                    f"        xn, m = sim._integrate_with_events(ctx, B{k}, t0, H_NS, x, u{k}, m)",
                    "        " + "".join(f"xn{k}_{i}, " for i in range(n)) + "= xn"]
        out.append(f"    st[{k}] = xn; md[{k}] = m")
        finite_terms += [f"xn{k}_{i}" for i in range(n)]
    if finite_terms:
        out += [f"    if not isfinite({' + '.join(finite_terms)}):",
                "        sim._raise_non_finite(ctx, t0 + H_NS)"]
    out += ["    ctx.time_ns = t0 + H_NS", "    t_s = t1_s"] + outputs + [""]
    return "\n".join(out)


def _rk4_lines(k: int, n: int, block, inliner: Inliner) -> list[str]:
    """:func:`rk4_step` for block ``k`` with ``n`` states, written out: the same operations in the
    same order, so the result is bit-identical to calling it.

    ``block.derivatives_from_input_only``: the derivative depends on the held input alone, so the
    stages b, c, d equal a; ``f`` is called once and the final combination is the same expression
    with b = c = d = a.
    """
    idx = range(n)
    f = block.derivatives

    def vec(expr):  # a tuple literal of expr(i) for each state i
        return "(" + "".join(expr(i) + ", " for i in idx) + ")"

    def names(p):
        return ", ".join(f"{p}{i}" for i in idx) + ("," if n == 1 else "")

    def stage(result, t, x):
        return inliner.call(f"F{k}", f, [t, x, f"u{k}", "m"], names(result), "    ")

    lines = [f"    {names('x_')} = x"] + stage("a", "t0_s", "x")
    if block.derivatives_from_input_only:
        new = [f"    xn{k}_{i} = x_{i} + H_SIXTH * (a{i} + 2.0 * a{i} + 2.0 * a{i} + a{i})" for i in idx]
    else:
        lines += stage("b", "t0_s + H_HALF", vec(lambda i: f"x_{i} + H_HALF * a{i}"))
        lines += stage("c", "t0_s + H_HALF", vec(lambda i: f"x_{i} + H_HALF * b{i}"))
        lines += stage("d", "t0_s + H_S", vec(lambda i: f"x_{i} + H_S * c{i}"))
        new = [f"    xn{k}_{i} = x_{i} + H_SIXTH * (a{i} + 2.0 * b{i} + 2.0 * c{i} + d{i})" for i in idx]
    # the new state, component by component (xnk_i, kept for the finiteness check), then as a tuple
    return lines + new + [f"    xn = {vec(lambda i: f'xn{k}_{i}')}"]
