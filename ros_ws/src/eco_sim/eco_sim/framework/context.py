"""Context: everything that changes during a run — time, states, modes, signals, events.

A :class:`Context` belongs to one run of one :class:`~eco_sim.framework.diagram.Diagram`. Blocks
never keep any of it, so a second context of the same diagram is a second, independent vehicle, and
:meth:`Context.copy` is a snapshot that can be resumed later (Drake's context).

Time is integer nanoseconds (``time_ns``) and the count of completed steps (``step``); the float
seconds handed to blocks are derived from them, never accumulated.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

from eco_sim.errors import DiagramError


@dataclass(frozen=True)
class EventRecord:
    """A located zero crossing: when, where, which witness, and the mode it switched to."""

    time_ns: int
    block: str
    witness: str
    mode: Any


class Context:
    """Run state of a diagram. Create it with ``Simulator.create_context()``."""

    def __init__(self, diagram):
        self.diagram = diagram
        self.time_ns: int = 0
        self.step: int = 0
        self.signals: list[float] = [0.0] * len(diagram.signal_names)
        self.states: list[Any] = [None] * len(diagram.blocks)   # per block, by Diagram index
        self.modes: list[Any] = [None] * len(diagram.blocks)
        self.events: list[EventRecord] = []

    @property
    def time_s(self) -> float:
        return self.time_ns * 1e-9

    def get(self, signal: str) -> float:
        """Value of signal 'block.port' at the context's time."""
        return self.signals[self.diagram.signal_index(signal)]

    def state_of(self, block: str) -> Any:
        return self.states[self.diagram.block_index(block)]

    def mode_of(self, block: str) -> Any:
        return self.modes[self.diagram.block_index(block)]

    def set_source_state(self, block: str, value: Any) -> None:
        """Set the state of a source block (e.g. the driver's pedals), held until set again.

        The new value is read when the source next writes its output: at the next (sub)step.
        """
        i = self.diagram.block_index(block)
        if self.diagram.blocks[i].kind != "source":
            raise DiagramError(f"block '{block}' is a {self.diagram.blocks[i].kind} block, "
                               "not a source: its state cannot be set from outside")
        self.states[i] = value

    def copy(self) -> "Context":
        """An independent snapshot (the diagram itself is shared: it holds no run state)."""
        new = Context.__new__(Context)
        new.diagram = self.diagram
        new.time_ns = self.time_ns
        new.step = self.step
        new.signals = list(self.signals)
        new.states = copy.deepcopy(self.states)
        new.modes = copy.deepcopy(self.modes)
        new.events = list(self.events)
        return new
