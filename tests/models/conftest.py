"""Shared helpers of the vehicle-model tests: a schedule source block and the seed engine map."""

from pathlib import Path

import pytest

from eco_sim.framework.block import SourceBlock
from eco_sim.framework.diagram import DiagramBuilder
from eco_sim.framework.simulator import Simulator
from eco_sim.models.engine_map import EngineMap

REPO = Path(__file__).resolve().parents[2]
SEED_MAP = REPO / "config" / "engines" / "2L_Turbo_Gasoline.json"


class ScheduleSource(SourceBlock):
    """Outputs ``schedule(t_s)`` (a tuple, one value per port): a test input."""

    def __init__(self, name, ports, schedule):
        super().__init__(name)
        self.output_ports = tuple(ports)
        self.schedule = schedule

    def output(self, t_s, x):
        return tuple(self.schedule(t_s))


def run_blocks(blocks, connections, step_ns, n_steps, record, substeps=1):
    """Build a diagram of ``blocks`` (auto-connected plus ``connections``), run it, and return
    (context, list of (t_s, *values of the ``record`` signals)) after each step."""
    b = DiagramBuilder()
    for blk in blocks:
        b.add(blk)
    for src, dst in connections:
        b.connect(src, dst)
    b.auto_connect()
    sim = Simulator(b.build(), step_ns=step_ns, substeps=substeps)
    ctx = sim.create_context()
    rows = []
    for _ in range(n_steps):
        sim.advance(ctx, 1)
        rows.append((ctx.time_s,) + tuple(ctx.get(s) for s in record))
    return ctx, rows


@pytest.fixture(scope="session")
def seed_map():
    return EngineMap.from_json(SEED_MAP)


@pytest.fixture(scope="session")
def source_cls():
    """The :class:`ScheduleSource` class (test modules cannot import conftest in importlib mode)."""
    return ScheduleSource


@pytest.fixture(scope="session")
def run():
    """The :func:`run_blocks` helper."""
    return run_blocks
