"""Block framework (report §6): wiring checks, sort order, ZOH + RK4 update, events, contexts."""

import math

import pytest

from eco_sim.errors import AlgebraicLoopError, DiagramError, SimulationError
from eco_sim.framework import (DiagramBuilder, DynamicBlock, FunctionBlock, SinkBlock, Simulator,
                               SourceBlock, Witness)
from eco_sim.framework.sorting import sort_blocks


# -- small blocks for the tests ------------------------------------------------------------------
class Constant(SourceBlock):
    output_ports = ("y",)

    def __init__(self, name, value):
        super().__init__(name)
        self.value = value

    def output(self, t_s, x):
        return (self.value,)


class Input(SourceBlock):
    """Writes its state, set from outside (the report's input block)."""
    output_ports = ("y",)

    def initial_state(self):
        return 0.0

    def output(self, t_s, x):
        return (x,)


class Clock(SourceBlock):
    output_ports = ("t_s",)

    def output(self, t_s, x):
        return (t_s,)


class Gain(FunctionBlock):
    input_ports = ("u",)
    output_ports = ("y",)

    def __init__(self, name, k):
        super().__init__(name)
        self.k = k

    def output(self, u):
        return (self.k * u[0],)


class Integrator(DynamicBlock):
    """ẋ = u, y = x."""
    input_ports = ("u",)
    output_ports = ("y",)
    state_names = ("x",)

    def __init__(self, name, x0=0.0):
        super().__init__(name)
        self.x0 = x0

    def initial_state(self):
        return (self.x0,)

    def derivatives(self, t_s, x, u, mode):
        return (u[0],)

    def output(self, t_s, x, u, mode):
        return (x[0],)


class Decay(DynamicBlock):
    """ẋ = −x, no inputs."""
    output_ports = ("y",)
    state_names = ("x",)

    def initial_state(self):
        return (1.0,)

    def derivatives(self, t_s, x, u, mode):
        return (-x[0],)

    def output(self, t_s, x, u, mode):
        return (x[0],)


class Recorder(SinkBlock):
    input_ports = ("u",)

    def initial_state(self):
        return []

    def update(self, t_s, x, u):
        return x + [u[0]]


# -- sorting (§6.5) ------------------------------------------------------------------------------
def test_sort_reproduces_figure_22():
    """Nodes given as F, E, D, A, B, C, G sort to A, C, B, D, E, G, F (fig 22)."""
    adjacency = {"A": ["B", "C"], "B": ["D"], "C": ["D"], "D": ["E"], "E": ["F", "G"]}
    assert sort_blocks(list("FEDABCG"), adjacency) == list("ACBDEGF")


def test_sort_handles_a_long_chain_without_recursion_limit():
    n = 5000
    nodes = [f"n{i}" for i in range(n)]
    adjacency = {f"n{i}": [f"n{i + 1}"] for i in range(n - 1)}
    assert sort_blocks(list(reversed(nodes)), adjacency) == nodes


def test_diagram_update_order_follows_signals():
    b = DiagramBuilder()
    b.add(Constant("c", 2.0))
    b.add(Gain("g2", 3.0))
    b.add(Gain("g1", 5.0))
    b.connect("c.y", "g1.u")
    b.connect("g1.y", "g2.u")
    d = b.build()
    assert d.update_order == ("g1", "g2")
    ctx = Simulator(d, step_ns=1000).create_context()
    assert ctx.get("g2.y") == 30.0


def test_algebraic_loop_names_blocks_and_ports():
    b = DiagramBuilder()
    b.add(Gain("a", 1.0))
    b.add(Gain("b", 1.0))
    b.connect("a.y", "b.u")
    b.connect("b.y", "a.u")
    with pytest.raises(AlgebraicLoopError, match=r"algebraic loop: a\.y -> b\.u -> b\.y -> a\.u"):
        b.build()


def test_a_dynamic_block_breaks_a_loop():
    b = DiagramBuilder()
    b.add(Gain("k", -1.0))
    b.add(Integrator("i", x0=1.0))
    b.connect("i.y", "k.u")
    b.connect("k.y", "i.u")
    d = b.build()
    assert d.update_order == ("k",)


# -- wiring errors ----------------------------------------------------------------------------------
def _two_gains():
    b = DiagramBuilder()
    b.add(Constant("c", 1.0))
    b.add(Gain("g", 1.0))
    return b


def test_unknown_block_and_port_are_rejected():
    b = _two_gains()
    with pytest.raises(DiagramError, match=r"'x\.y': no block named 'x'"):
        b.connect("x.y", "g.u")
    with pytest.raises(DiagramError, match=r"block 'c' has no output port 'z' \(outputs: y\)"):
        b.connect("c.z", "g.u")
    with pytest.raises(DiagramError, match=r"block 'g' has no input port 'v'"):
        b.connect("c.y", "g.v")
    with pytest.raises(DiagramError, match="not of the form"):
        b.connect("c", "g.u")


def test_unconnected_input_is_rejected():
    b = _two_gains()
    with pytest.raises(DiagramError, match=r"unconnected input port\(s\): g\.u"):
        b.build()
    b.connect("c.y", "g.u")
    assert b.build().update_order == ("g",)


def test_second_writer_to_an_input_is_rejected():
    b = _two_gains()
    b.add(Constant("d", 2.0))
    b.connect("c.y", "g.u")
    with pytest.raises(DiagramError, match=r"input 'g\.u' is connected already, to 'c\.y'"):
        b.connect("d.y", "g.u")


def test_duplicate_block_name_is_rejected():
    b = _two_gains()
    with pytest.raises(DiagramError, match="named 'g' is in the diagram already"):
        b.add(Gain("g", 2.0))


def test_auto_connect_by_name_and_ambiguity():
    class Speed(SourceBlock):
        output_ports = ("u",)

        def output(self, t_s, x):
            return (4.0,)

    b = DiagramBuilder()
    b.add(Speed("s"))
    b.add(Gain("g", 2.0))
    b.auto_connect()
    ctx = Simulator(b.build(), step_ns=1000).create_context()
    assert ctx.get("g.y") == 8.0

    b = DiagramBuilder()
    b.add(Speed("s1"))
    b.add(Speed("s2"))
    b.add(Gain("g", 2.0))
    with pytest.raises(DiagramError, match=r"'g\.u' could come from 's1\.u' or 's2\.u'"):
        b.auto_connect()


# -- update algorithm (§6.4) ---------------------------------------------------------------------
def test_inputs_are_held_over_a_step():
    """Integrating u = t with the input held gives the left Riemann sum x_n = h²·n(n−1)/2."""
    b = DiagramBuilder()
    b.add(Clock("clock"))
    b.add(Integrator("i"))
    b.connect("clock.t_s", "i.u")
    sim = Simulator(b.build(), step_ns=250_000_000)  # h = 0.25 s
    ctx = sim.create_context()
    sim.advance(ctx, 8)
    h, n = 0.25, 8
    assert ctx.get("i.y") == pytest.approx(h * h * n * (n - 1) / 2, abs=1e-15)
    assert ctx.time_ns == 2_000_000_000 and ctx.step == 8


def test_rk4_is_fourth_order():
    """Error of ẋ = −x at t = 1 s falls 16-fold when h halves (forward Euler: 2-fold)."""
    errors = []
    for step_ns in (200_000_000, 100_000_000):
        b = DiagramBuilder()
        b.add(Decay("d"))
        sim = Simulator(b.build(), step_ns=step_ns)
        ctx = sim.create_context()
        sim.advance_to(ctx, 1_000_000_000)
        errors.append(abs(ctx.get("d.y") - math.exp(-1.0)))
    assert 14.0 < errors[0] / errors[1] < 18.0
    # one RK4 step of h = 0.1 s gives the Taylor series of e^{-h} to h⁴
    h = 0.1
    assert errors[1] < 10 * h ** 5 / 120


def test_input_only_derivative_is_evaluated_once_and_matches_full_rk4_to_the_bit():
    """A block declaring ``derivatives_from_input_only`` gets one f call per sub-step, same result."""
    class CountingIntegrator(Integrator):
        calls = 0

        def derivatives(self, t_s, x, u, mode):
            type(self).calls += 1
            return (u[0],)

    class HeldIntegrator(CountingIntegrator):
        derivatives_from_input_only = True

    results = {}
    for cls in (CountingIntegrator, HeldIntegrator):
        b = DiagramBuilder()
        b.add(Clock("clock"))
        b.add(Gain("g", 0.37))
        b.add(cls("i", 0.1))
        b.connect("clock.t_s", "g.u")
        b.connect("g.y", "i.u")
        sim = Simulator(b.build(), step_ns=3_000_000)
        ctx = sim.create_context()
        cls.calls = 0
        sim.advance(ctx, 1000)
        results[cls] = (ctx.get("i.y"), cls.calls)
    assert results[HeldIntegrator][0] == results[CountingIntegrator][0]   # bit for bit
    assert (results[CountingIntegrator][1], results[HeldIntegrator][1]) == (4000, 1000)


def test_substeps_equal_a_finer_step():
    runs = []
    for step_ns, substeps in ((100_000_000, 10), (10_000_000, 1)):
        b = DiagramBuilder()
        b.add(Decay("d"))
        sim = Simulator(b.build(), step_ns=step_ns, substeps=substeps)
        ctx = sim.create_context()
        sim.advance_to(ctx, 1_000_000_000)
        runs.append(ctx.get("d.y"))
    assert runs[0] == runs[1]


def test_sources_and_functions_update_after_dynamics_sinks_last():
    """After a step, functions see the new dynamic outputs and sinks the new function outputs."""
    b = DiagramBuilder()
    b.add(Constant("one", 1.0))
    b.add(Integrator("i"))
    b.add(Gain("g", 10.0))
    b.add(Recorder("rec"))
    b.connect("one.y", "i.u")
    b.connect("i.y", "g.u")
    b.connect("g.y", "rec.u")
    sim = Simulator(b.build(), step_ns=100_000_000)
    ctx = sim.create_context()
    sim.advance(ctx, 3)
    assert ctx.state_of("rec") == pytest.approx([0.0, 1.0, 2.0, 3.0])


def test_input_block_holds_value_set_from_outside():
    b = DiagramBuilder()
    b.add(Input("pedal"))
    b.add(Integrator("i"))
    b.connect("pedal.y", "i.u")
    sim = Simulator(b.build(), step_ns=1_000_000_000)
    ctx = sim.create_context()
    ctx.set_source_state("pedal", 2.0)
    sim.advance(ctx, 1)      # the integrator read u_0 = 0 (written at initialisation)
    assert ctx.get("i.y") == 0.0
    sim.advance(ctx, 2)      # then u = 2 held
    assert ctx.get("i.y") == 4.0
    with pytest.raises(DiagramError, match="not a source"):
        ctx.set_source_state("i", 1.0)


def test_non_finite_state_raises_with_block_and_time():
    class Blow(Decay):
        def derivatives(self, t_s, x, u, mode):
            return (math.inf,)

    b = DiagramBuilder()
    b.add(Blow("b"))
    sim = Simulator(b.build(), step_ns=1_000_000)
    ctx = sim.create_context()
    with pytest.raises(SimulationError, match=r"state is not finite \(t=0\.001000000 s, block 'b'"):
        sim.advance(ctx)


def test_step_must_be_integer_ns_and_divisible_by_substeps():
    b = DiagramBuilder()
    b.add(Decay("d"))
    d = b.build()
    with pytest.raises(ValueError, match="positive integer"):
        Simulator(d, step_ns=0.001)
    with pytest.raises(ValueError, match="dividing"):
        Simulator(d, step_ns=1000, substeps=3)
    assert Simulator(d, step_ns=1000, substeps=4).substep_ns == 250
    sim = Simulator(d, step_ns=1000)
    ctx = sim.create_context()
    with pytest.raises(ValueError, match="cannot advance"):
        sim.advance_to(ctx, 1500)


# -- events ----------------------------------------------------------------------------------------
class Ramp(DynamicBlock):
    """ẋ = 1 from x = −0.5; when x rises through 0, reset x to −1 and count the reset in the mode."""
    output_ports = ("x",)
    state_names = ("x",)

    def __init__(self, name):
        super().__init__(name)
        self.witnesses = (Witness("x_zero", lambda t, x, u, m: x[0], self._reset, "rising"),)

    def initial_state(self):
        return (-0.5,)

    def initial_mode(self):
        return 0

    def derivatives(self, t_s, x, u, mode):
        return (1.0,)

    def output(self, t_s, x, u, mode):
        return (x[0],)

    def _reset(self, t_s, x, u, mode):
        return mode + 1, (-1.0,)


def test_event_is_located_within_the_step_not_a_step_late():
    b = DiagramBuilder()
    b.add(Ramp("r"))
    sim = Simulator(b.build(), step_ns=300_000_000)   # crossing at 0.5 s, inside step 2
    ctx = sim.create_context()
    sim.advance(ctx, 2)                               # t = 0.6 s
    (event,) = ctx.events
    assert abs(event.time_ns - 500_000_000) <= 1
    assert event.block == "r" and event.witness == "x_zero" and event.mode == 1
    # reset to −1 at 0.5 s, then 0.1 s of ẋ = 1
    assert ctx.get("r.x") == pytest.approx(-0.9, abs=2e-9)


def test_falling_witness_ignores_rising_crossings():
    class Up(Ramp):
        def __init__(self, name):
            DynamicBlock.__init__(self, name)
            self.witnesses = (Witness("x_zero", lambda t, x, u, m: x[0], self._reset, "falling"),)

    b = DiagramBuilder()
    b.add(Up("r"))
    sim = Simulator(b.build(), step_ns=300_000_000)
    ctx = sim.create_context()
    sim.advance(ctx, 2)
    assert ctx.events == [] and ctx.get("r.x") == pytest.approx(0.1)


def test_witness_activity_follows_the_mode():
    """``active(mode)`` is asked again whenever the mode changes (the simulator remembers the answer
    for the last mode): a witness active only in even modes fires at the first crossing (mode 0 -> 1)
    and then sleeps through the second, so x rises on past zero."""
    class Sleepy(Ramp):
        def __init__(self, name):
            DynamicBlock.__init__(self, name)
            self.witnesses = (Witness("x_zero", lambda t, x, u, m: x[0], self._reset, "rising",
                                      lambda m: m % 2 == 0),)

    b = DiagramBuilder()
    b.add(Sleepy("r"))
    sim = Simulator(b.build(), step_ns=100_000_000)
    ctx = sim.create_context()
    sim.advance(ctx, 30)          # 3 s: x = -0.5 + 0.5 → reset to -1 (mode 1), then rises unchecked
    assert [e.mode for e in ctx.events] == [1]
    assert ctx.get("r.x") == pytest.approx(1.5, abs=1e-9)


def test_huge_finite_states_are_not_called_non_finite():
    """The finiteness check sums the states; a sum that overflows while every state is finite
    must not stop the run."""
    class Big(Decay):
        def initial_state(self):
            return (1e308,)

        def derivatives(self, t_s, x, u, mode):
            return (0.0,)

    b = DiagramBuilder()
    b.add(Big("a"))
    b.add(Big("b"))
    sim = Simulator(b.build(), step_ns=1_000_000)
    ctx = sim.create_context()
    sim.advance(ctx, 3)
    assert ctx.get("a.y") == ctx.get("b.y") == 1e308 and ctx.step == 3


def test_witness_direction_must_be_known():
    with pytest.raises(ValueError, match="direction"):
        Witness("w", lambda *a: 0.0, lambda *a: (None, ()), "sideways")


# -- contexts --------------------------------------------------------------------------------------
def _decay_sim():
    b = DiagramBuilder()
    b.add(Ramp("r"))
    b.add(Decay("d"))
    return Simulator(b.build(), step_ns=70_000_000)


def test_two_contexts_of_one_diagram_are_independent():
    sim = _decay_sim()
    a, b = sim.create_context(), sim.create_context()
    sim.advance(a, 10)
    assert b.time_ns == 0 and b.get("d.y") == 1.0 and b.events == []
    sim.advance(b, 10)
    assert a.signals == b.signals and a.events == b.events


def test_copy_and_resume_is_bit_identical_to_a_straight_run():
    sim = _decay_sim()
    straight = sim.create_context()
    sim.advance(straight, 20)
    ctx = sim.create_context()
    sim.advance(ctx, 7)
    snapshot = ctx.copy()
    sim.advance(ctx, 3)                  # diverge the original
    sim.advance(snapshot, 13)
    assert snapshot.signals == straight.signals and snapshot.states == straight.states
    assert snapshot.events == straight.events


def test_reset_returns_to_the_initial_condition():
    sim = _decay_sim()
    ctx = sim.create_context()
    first = list(ctx.signals)
    sim.advance(ctx, 15)
    sim.reset(ctx)
    assert ctx.signals == first and ctx.time_ns == 0 and ctx.step == 0 and ctx.events == []


def test_refresh_outputs_shows_a_new_source_state_at_once_and_holds_it_over_the_next_step():
    b = DiagramBuilder()
    b.add(Input("pedal"))
    b.add(Gain("g", 3.0))
    b.add(Integrator("i"))
    b.connect("pedal.y", "g.u")
    b.connect("g.y", "i.u")
    sim = Simulator(b.build(), step_ns=1_000_000_000)
    ctx = sim.create_context()
    ctx.set_source_state("pedal", 2.0)
    assert ctx.get("g.y") == 0.0           # not yet: the outputs are those of t = 0
    sim.refresh_outputs(ctx)
    assert ctx.get("g.y") == 6.0
    sim.advance(ctx, 1)                    # the integrator held u = 6 over the whole step
    assert ctx.get("i.y") == 6.0
