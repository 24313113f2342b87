"""The recorder's logic without ROS: sim time and step of each message, deterministic order.

Messages arrive from DDS in no defined order across topics. :class:`StepOrderedRecorder` files each
message under its sim step — the ``step`` field of eco_msgs states, else ``stamp // step_ns`` for
a stamped message or /clock, else the newest step seen — and writes a step's messages only once the
sim has moved ``lag_steps`` beyond it **and** the first message of a later step came
``lag_wall_s`` of wall time ago, sorted by (step, topic, arrival index). The wall-time lag is for DDS: a message whose first
transmission was lost (a subscriber that had not finished matching, or fell behind) is repeated
on the publisher's heartbeat, every 100 ms with env.sh's profile (3 s by Fast DDS's default), and arrives after newer ones. Equal sim stamps
are therefore never reordered on replay, and two recordings of the same run are byte-identical.
The log time of a message is its header stamp (or /clock time); for a message without one, the newest /clock
time (sim clock, never the wall). ``step_ns`` is given, or learnt from the first eco_msgs state
whose stamp is a whole multiple of its step.

``expected_topics``: the topics the sim publishes in every round (the recorder passes the selected
ones of :func:`eco_sim.description.round_topics`). Until each has delivered a message, no step is
written (for at most ``match_wait_s`` of wall time after the first message): on a loaded machine
DDS may match the recorder's reader of one topic seconds after the others, and the sim's first
messages on it then arrive, repaired from the sim's history, long after the later steps of the
other topics; holding the steps keeps them in their place.
"""

from __future__ import annotations

import heapq
import time
from collections import defaultdict

from eco_driver.bag.cdr import stamp_and_step
from eco_driver.bag.msgdefs import normalize, stamp_layout
from eco_driver.bag.writer import BagWriter


INPUT_TOPICS = frozenset({"/driver/pedal_demand", "/joy"})
"""Topics of commands to the sim: any node may publish them, and the step or stamp a demand claims
is its sender's word, not the sim's: one further ahead of the newest sim step seen than the lag
(``step = 2^64 - 1``) is filed under the newest step, at the /clock time."""


class StepOrderedRecorder:
    def __init__(self, writer: BagWriter, step_ns: int | None = None, lag_steps: int = 2000,
                 lag_wall_s: float = 4.0, wall_clock=time.monotonic, expected_topics=(),
                 match_wait_s: float = 30.0):
        self.writer = writer
        self.step_ns = step_ns
        self.lag_steps = lag_steps
        self.lag_wall_s = lag_wall_s
        self._wall_clock = wall_clock
        self._passed: dict[int, float] = {}       # buffered step -> wall time the sim was seen past it
        self._steps: list[int] = []                # the buffered steps, a heap
        self._layouts: dict[str, str] = {}
        self._buffer: dict[int, list] = defaultdict(list)
        self._arrival = 0
        self.clock_ns = 0
        self.max_step = 0
        self.flushed_through = -1
        self.late_messages = 0            # arrived for a step already written (written late)
        self.received = 0
        #: Expected topics that have delivered nothing yet; while any is missing (and for at most
        #: match_wait_s after the first message) no step is written.
        self.missing_topics: set[str] = set(expected_topics)
        self.match_wait_s = match_wait_s
        self._first_wall: float | None = None
        self.gave_up_waiting = False      # match_wait_s passed with a topic still missing

    def add_topic(self, topic: str, type_name: str, offered_qos: str = "") -> None:
        self.writer.add_topic(topic, type_name, offered_qos)
        self._layouts[topic] = stamp_layout(normalize(type_name))

    def _step_of_time(self, t_ns: int) -> int:
        return t_ns // self.step_ns if self.step_ns else self.max_step

    def add(self, topic: str, data: bytes) -> None:
        """File one serialized message (the topic must have been added)."""
        layout = self._layouts[topic]
        t_ns, step = stamp_and_step(data, layout)
        if step is not None:
            if self.step_ns is None and step > 0 and t_ns and t_ns % step == 0 and topic not in INPUT_TOPICS:
                self.step_ns = t_ns // step
        elif t_ns is not None:
            step = self._step_of_time(t_ns)
        else:
            step = self.max_step
        if topic in INPUT_TOPICS and step > self.max_step + self.lag_steps:
            step, t_ns = self.max_step, None       # a claim far ahead of the sim: filed on arrival
        if layout == "clock" and t_ns is not None:
            self.clock_ns = max(self.clock_ns, t_ns) if t_ns else 0
        log_ns = t_ns if t_ns is not None else self.clock_ns   # a stamp of 0 is a sim time too
        late = step <= self.flushed_through
        if late:
            self.late_messages += 1
        if step not in self._buffer:
            heapq.heappush(self._steps, step)
            if late:                             # written already: late anyway, wait no longer
                self._passed[step] = float("-inf")
            elif step < self.max_step:
                self._passed[step] = self._wall_clock()
        self._buffer[step].append((topic, self._arrival, log_ns, data))
        self._arrival += 1
        self.received += 1
        if topic in self.missing_topics:
            self.missing_topics.discard(topic)
            if not self.missing_topics and not self.gave_up_waiting:
                # The last one has come: its first messages are arriving now, repaired, so the
                # steps held so far get the wall-time lag again from now on.
                now = self._wall_clock()
                for s, seen in self._passed.items():
                    if seen != float("-inf"):
                        self._passed[s] = now
        if self._first_wall is None:
            self._first_wall = self._wall_clock()
        if step > self.max_step:
            if self.max_step in self._buffer:
                self._passed.setdefault(self.max_step, self._wall_clock())
            self.max_step = step
        self.flush(self.max_step - self.lag_steps, aged=True)

    def flush(self, through_step: int | None = None, aged: bool = False) -> int:
        """Write every buffered step ≤ ``through_step`` (all if None), in order; with ``aged``
        stop at the first step the sim was seen past less than ``lag_wall_s`` ago. Returns the
        number of messages written."""
        n = 0
        if aged and self._waiting_for_a_topic():
            return 0
        oldest_allowed = self._wall_clock() - self.lag_wall_s if aged else None
        while self._steps and (through_step is None or self._steps[0] <= through_step):
            s = self._steps[0]
            if oldest_allowed is not None and self._passed.get(s, float("inf")) > oldest_allowed:
                break
            heapq.heappop(self._steps)
            self._passed.pop(s, None)
            for topic, _, log_ns, data in sorted(self._buffer.pop(s), key=lambda m: (m[0], m[1])):
                self.writer.write(topic, data, log_ns, s)
                n += 1
            self.flushed_through = max(self.flushed_through, s)
        return n

    def _waiting_for_a_topic(self) -> bool:
        if not self.missing_topics or self.gave_up_waiting or self._first_wall is None:
            return False
        if self._wall_clock() - self._first_wall < self.match_wait_s:
            return True
        self.gave_up_waiting = True
        return False

    def pending(self) -> int:
        return sum(len(v) for v in self._buffer.values())


class TwoSources(Exception):
    """A second publisher of a sim topic: a bag holds one run of one sim. The message says which
    topic and what gave it away."""


class SourceGuard:
    """Refuses a second source of the sim's topics, from what each message shows on arrival.

    For each guarded topic (the topics only the sim publishes: its outputs and /eco_sim/config)
    one DDS writer delivers in order, so its ``publication_sequence_number`` (rclpy's message info)
    only grows, and a state's ``step`` only grows (a topic may repeat a step where the sim
    publishes twice in one step: /driver/pedal_applied, /diagnostics). A sequence number that does
    not grow, or a step that goes back, is a second writer — a second sim, ``eco-bag play`` of a
    bag, a node publishing on a sim topic — or the same sim reset to step 0: either way a second
    run. :meth:`check` raises :class:`TwoSources` on it, before the message is recorded. The very
    message just taken delivered again (the same number and bytes) is the middleware repeating
    itself, and the same bytes at the same step under a new number the sim repeating itself (a
    paused sim's /clock); neither is a second source: both are dropped and counted
    (``duplicates``)."""

    REPEATS_A_STEP = ("/driver/pedal_applied", "/diagnostics")

    def __init__(self, guarded: set[str]):
        self.guarded = set(guarded)
        self._sequence: dict[str, int] = {}
        self._step: dict[str, int] = {}
        self._last: dict[str, bytes] = {}
        self.duplicates = 0                 # the same message delivered twice: dropped

    def check(self, topic: str, sequence: int | None, step: int | None, data: bytes = b"") -> bool:
        """Raise :class:`TwoSources` on a second source; True for a message to drop: the very
        message just taken, delivered again (the same number and bytes: the middleware
        repeating itself, not a second source)."""
        if topic not in self.guarded:
            return False
        last_data = self._last.get(topic)
        if sequence:                    # 0: the middleware does not number its messages
            last = self._sequence.get(topic)
            if last is not None and sequence == last and data and data == last_data:
                self.duplicates += 1
                return True
            if last is not None and sequence <= last:
                raise TwoSources(f"{topic}: a message numbered {sequence} by its publisher after "
                                 f"one numbered {last}: a second publisher (another sim on this "
                                 f"domain, a replay, or a node publishing on a sim topic)")
            self._sequence[topic] = sequence
        elif data and data == last_data:
            self.duplicates += 1
            return True
        if step is not None:
            last = self._step.get(topic)
            if last is not None and step == last and data and data == last_data:
                # the sim sending its last message again, unchanged (a paused sim repeats /clock
                # and /diagnostics so that late nodes see it): a repeat, not a second run
                self.duplicates += 1
                return True
            if last is not None and (step < last or (step == last and topic not in self.REPEATS_A_STEP)):
                raise TwoSources(f"{topic}: step {step} after step {last}: a second run (another "
                                 f"sim on this domain, or this sim reset)")
            self._step[topic] = step
        self._last[topic] = data
        return False
