"""Ghosts: what a recorded driver did, re-simulated from its bag.

::

    python -m eco_driver.game.ghost BAG [-o ghost.json]

A ghost is the car's position every :data:`GHOST_PERIOD_S` of sim time, ``[(t_s, position_m)]``,
as the re-simulation of a bag gives it: ``eco-bag verify``'s own re-simulation
(:func:`eco_driver.bag.verify.verify_bags`, which sets the pedals the sim applied, step by step,
and compares every recorded output) with a hook on what it publishes. So one run of the physics
gives both the verdict (a ghost counts only when it is ``identical``: the bag is exactly what the
sim did) and the ghost, and the ghost is exactly what that driver did with this code. The player's
best run and the eco reference driver's drive (:mod:`eco_driver.game.reference_bag`) are made the
same way.

The command prints the verdict first, as ``eco-bag verify`` does, writes the ghost with ``-o`` and
exits 0 only for ``identical``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

GHOST_PERIOD_S = 0.5
NS_PER_S = 1_000_000_000


class GhostTrace:
    """The on_publish hook of a re-simulation: /vehicle/state's position every period of sim time."""

    def __init__(self, period_s: float = GHOST_PERIOD_S):
        self.period_ns = round(period_s * NS_PER_S)
        self.next_ns = 0
        self.points: list[tuple[float, float]] = []
        self.last: tuple[int, float, float] | None = None      # (t_ns, position_m, speed_m_s)

    def __call__(self, topic: str, msg) -> None:
        if topic != "/vehicle/state":
            return
        if isinstance(msg, (bytes, bytearray, memoryview)):     # a sim that publishes CDR bytes
            from eco_msgs.msg import VehicleState
            from rclpy.serialization import deserialize_message
            msg = deserialize_message(bytes(msg), VehicleState)
        t_ns = msg.header.stamp.sec * NS_PER_S + msg.header.stamp.nanosec
        self.last = (t_ns, float(msg.position_m), float(msg.speed_m_s))
        if t_ns >= self.next_ns:
            self.points.append((round(t_ns / NS_PER_S, 3), round(float(msg.position_m), 2)))
            self.next_ns += self.period_ns


def ghost_of_bag(bag: str | Path):
    """``(verdict, ghost)`` of a recorded drive: ``verify_bags`` with a :class:`GhostTrace` hook.
    The ghost also holds the last re-simulated position (the finish), so it ends where the drive did."""
    from eco_driver.bag.verify import verify_bags

    trace = GhostTrace()
    verdict = verify_bags([Path(bag)], on_publish=trace)
    ghost = list(trace.points)
    if trace.last is not None and (not ghost or round(trace.last[0] / NS_PER_S, 3) > ghost[-1][0]):
        ghost.append((round(trace.last[0] / NS_PER_S, 3), round(trace.last[1], 2)))
    return verdict, ghost


def write_json(path: Path, data) -> None:
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(data, indent=1))
    os.replace(tmp, path)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m eco_driver.game.ghost", description=__doc__.split("\n\n")[0])
    p.add_argument("bag", help="the bag folder of a drive")
    p.add_argument("-o", "--output", help="write the ghost ([[t_s, position_m], ...]) as JSON here")
    args = p.parse_args(argv)
    from eco_driver.bag import BagError
    try:
        verdict, ghost = ghost_of_bag(args.bag)
    except (BagError, OSError) as e:
        print(f"ghost: {args.bag}: {e}", file=sys.stderr)
        return 2
    for note in verdict.notes:
        print(f"eco-bag verify: note: {note}", file=sys.stderr)
    print(verdict.summary)
    for line in verdict.details:
        print(f"  {line}")
    if args.output and verdict.ok:
        write_json(Path(args.output), [list(p) for p in ghost])
    return 0 if verdict.ok else 1


if __name__ == "__main__":
    sys.exit(main())
