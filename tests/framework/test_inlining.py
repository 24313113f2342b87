"""Inlining of block methods into the generated sub-step (eco_sim.framework.inlining).

The claim: an inlined body computes exactly what the call computes. Checked bit for bit on the
shipped drives (rows and events), and on small blocks built to trip an inliner up: several
returns, a parameter the body reassigns, locals named like the sub-step's own variables, module
globals and builtins. Bodies the inliner must leave alone (a loop, a closure, a lambda, source that
no longer matches the imported code) keep their call and still run.
"""

from __future__ import annotations

import dataclasses
import functools
import importlib.util
import math
import re
import traceback

import pytest

import eco_sim.scenario.runner as runner
from eco_sim.config.scenario import load_scenario
from eco_sim.framework.block import DynamicBlock, FunctionBlock, SourceBlock, Witness
from eco_sim.framework.diagram import DiagramBuilder
from eco_sim.framework.inlining import Inliner
from eco_sim.framework.simulator import Simulator
from eco_sim.validation.paths import config_dir

LIMIT = 2.0          # a module global read by a body below


class Ramp(SourceBlock):
    output_ports = ("y",)

    def output(self, t_s, x):
        return (t_s,)


class Tricky(DynamicBlock):
    """ẋ0 = u − x0 with a cap, ẋ1 = x0; locals named like the generated code's, several returns,
    the parameter ``x`` reassigned, a module global and a builtin."""

    input_ports = ("u",)
    output_ports = ("y", "z")
    state_names = ("p", "q")

    def initial_state(self):
        return (0.0, 0.0)

    def initial_mode(self):
        return 1

    def derivatives(self, t_s, x, u, mode):
        sig, x_0 = x            # the sub-step's own names, as locals of the body
        a0 = u[0] - sig
        g_LIMIT = 0.0           # a local named like a bound global would be by a careless prefix
        if a0 > LIMIT + g_LIMIT:
            return (LIMIT, x_0 * 0.0 + sig)
        x = (abs(a0), sig)      # reassigns the parameter: the caller's x must not change
        if mode < 0:
            return (-x[0], x[1])
        return (a0, x[1])

    def update_mode(self, t_s, x, u, mode):
        if x[0] > 0.5:
            return -mode if mode > 0 else mode, x
        return mode, x

    def output(self, t_s, x, u, mode):
        return (x[0], math.floor(x[1] * 8.0) / 8.0)


class Doubler(FunctionBlock):
    input_ports = ("y",)
    output_ports = ("w",)

    def output(self, u):
        total = 0.0
        for v in u:             # a loop: never inlined
            total += 2.0 * v
        return (total,)


def _tricky_sim(inline):
    b = DiagramBuilder()
    b.add(Ramp("ramp"))
    b.add(Tricky("t"))
    b.add(Doubler("d"))
    b.connect("ramp.y", "t.u")
    b.connect("t.y", "d.y")
    return Simulator(b.build(), step_ns=10_000_000, inline=inline)


def _trajectory(sim, steps=300):
    ctx = sim.create_context()
    rows = []
    for _ in range(steps):
        sim.advance(ctx)
        rows.append((tuple(ctx.signals), tuple(ctx.states[1]), ctx.modes[1]))
    return rows


def test_tricky_block_inlined_gives_the_calls_results_bit_for_bit():
    inlined, called = _tricky_sim(True), _tricky_sim(False)
    assert called.inlined_calls == 0
    assert inlined.inlined_calls >= 6          # update_mode, 4 stages, output (not Doubler)
    assert re.search(r"\b_g\d+_LIMIT\b", inlined.source)       # the module global, bound by name
    assert not re.search(r"\bfor\b.*\bin\b", inlined.source.split("def substep")[1])
    assert "B2.output(" in inlined.source      # the loop kept its call
    a, b = _trajectory(inlined), _trajectory(called)
    assert a == b
    assert any(mode == -1 for _, _, mode in a)  # the mode switch (and so both returns) happened


def test_closures_lambdas_and_stale_source_keep_their_call(tmp_path, monkeypatch):
    ns = {}
    factor = 3.0

    def closure(t_s, x, u, mode):
        return (factor * x[0],)

    inliner = Inliner(ns)
    assert inliner.call("F", closure, ["t", "x", "u", "m"], "a0,", "") == ["a0, = F(t, x, u, m)"]
    assert inliner.call("F", lambda t, x, u, m: (0.0,), ["t", "x", "u", "m"], "a0,", "") == \
        ["a0, = F(t, x, u, m)"]
    # a module whose file changed after import: the running code is not the file's code
    import linecache
    mods = []
    for name, term in (("stale_a", "1.0"), ("stale_b", "3.0")):
        path = tmp_path / f"{name}.py"
        path.write_text(f"def f(t_s, x, u, mode):\n    return (x[0] + {term},)\n")
        spec = importlib.util.spec_from_file_location(name, path)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        mods.append((mod, path))
    (a, path_a), (b, path_b) = mods
    inlined_a = Inliner({}).call("F", a.f, ["t", "x", "u", "m"], "a0,", "")
    assert inlined_a != ["a0, = F(t, x, u, m)"] and "x[0] + 1.0" in inlined_a[-1]
    for path in (path_a, path_b):
        path.write_text("def f(t_s, x, u, mode):\n    return (x[0] + 2.0,)\n")
        linecache.checkcache(str(path))
    # b was never read before its file changed: its call stays; a keeps the body it was checked with
    assert Inliner({}).call("F", b.f, ["t", "x", "u", "m"], "a0,", "") == ["a0, = F(t, x, u, m)"]
    assert Inliner({}).call("F", a.f, ["t", "x", "u", "m"], "a0,", "") == inlined_a


def test_an_error_in_an_inlined_body_is_raised_with_its_line_shown():
    class Breaks(Tricky):
        def derivatives(self, t_s, x, u, mode):
            rate = 1.0 / (u[0] - u[0])      # ZeroDivisionError
            return (rate, rate)

    b = DiagramBuilder()
    b.add(Ramp("ramp"))
    b.add(Breaks("t"))
    b.connect("ramp.y", "t.u")
    sim = Simulator(b.build(), step_ns=10_000_000, inline=True)
    assert sim.inlined_calls >= 4
    ctx = sim.create_context()
    with pytest.raises(ZeroDivisionError) as err:
        sim.advance(ctx)
    text = "".join(traceback.format_exception(err.value))
    assert "1.0 / (u1[0] - u1[0])" in text and "<eco_sim step of" in text


def _shipped(name, duration_s=None):
    s = load_scenario(config_dir() / "scenarios" / name)
    return s if duration_s is None else dataclasses.replace(s, duration_s=duration_s)


@pytest.mark.parametrize("name, duration_s", [
    ("pull_away_flat.yaml", None), ("hold_on_slope.yaml", None),
    ("validation/mixed_600s.yaml", 130.0), ("validation/pull_away_convergence.yaml", None)])
def test_shipped_drives_are_bit_identical_inlined_or_called(monkeypatch, name, duration_s):
    scenario = _shipped(name, duration_s)
    results = {}
    for inline in (True, False):
        monkeypatch.setattr(runner, "Simulator", functools.partial(Simulator, inline=inline))
        sim, ctx = runner.build_simulation(scenario)
        results[inline] = (sim.inlined_calls,
                           runner.run(sim, ctx, scenario.step_count, scenario.output_decimation))
    (n_inlined, a), (n_called, b) = results[True], results[False]
    assert n_called == 0 and n_inlined >= 20   # derivatives, witnesses, modes and outputs
    assert a.rows == b.rows and len(a.rows) > 100
    assert [(e.time_ns, e.block, e.witness, e.mode) for e in a.events] == \
        [(e.time_ns, e.block, e.witness, e.mode) for e in b.events]


def test_module_level_function_and_witness_of_another_object_are_inlined():
    class Stop(DynamicBlock):
        output_ports = ("v",)
        state_names = ("v",)

        def __init__(self, name):
            super().__init__(name)
            self.witnesses = (Witness("zero", self._speed, self._stop, "falling"),)

        def initial_state(self):
            return (1.0,)

        def derivatives(self, t_s, x, u, mode):
            return (-1.0,)

        def output(self, t_s, x, u, mode):
            return (x[0],)

        def _speed(self, t_s, x, u, mode):
            return x[0]

        def _stop(self, t_s, x, u, mode):
            return mode, (0.0,)

    b = DiagramBuilder()
    b.add(Stop("s"))
    sims = [Simulator(b.build(), step_ns=300_000_000, inline=i) for i in (True, False)]
    assert "W0_0(" not in sims[0].source and "W0_0(" in sims[1].source
    ctxs = [s.create_context() for s in sims]
    for s, c in zip(sims, ctxs):
        s.advance(c, 5)
    assert ctxs[0].states == ctxs[1].states and ctxs[0].events == ctxs[1].events
    assert abs(ctxs[0].events[0].time_ns - 1_000_000_000) <= 1      # the stop, at 1 s


def test_environment_switch_turns_inlining_off(monkeypatch):
    monkeypatch.setenv("ECO_SIM_INLINE", "0")
    assert _tricky_sim(None).inlined_calls == 0
    monkeypatch.setenv("ECO_SIM_INLINE", "1")
    assert _tricky_sim(None).inlined_calls > 0
    monkeypatch.delenv("ECO_SIM_INLINE")
    assert _tricky_sim(None).inlined_calls > 0


def test_generated_source_leaves_the_line_cache_with_its_simulator():
    import gc
    import linecache
    sim = _tricky_sim(True)
    names = [n for n in linecache.cache if n.startswith("<eco_sim step") and f"{id(sim):x}" in n]
    assert len(names) == 1
    del sim
    gc.collect()
    assert names[0] not in linecache.cache
