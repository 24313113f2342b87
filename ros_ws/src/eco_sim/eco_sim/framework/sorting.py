"""Update order of the direct-feedthrough blocks: the report's topological sort (§6.5, fig 21).

The graph has one node per block whose output depends directly on its input (function blocks, and
dynamic blocks that declare ``direct_feedthrough``) and an edge ``a → b`` when an output of ``a`` is
an input of ``b``. Depth-first search from every node in the given order pushes a node after all
the nodes it reaches; the reversed stack is an update order (fig 22). A node met again while it is
still on the search path closes a cycle: an algebraic loop, reported with the path that forms it.
"""

from __future__ import annotations

from typing import Callable, Hashable, Sequence

from eco_sim.errors import AlgebraicLoopError

_UNVISITED, _ON_PATH, _DONE = 0, 1, 2


def sort_blocks(nodes: Sequence[Hashable], adjacency: dict[Hashable, Sequence[Hashable]],
                describe_edge: Callable[[Hashable, Hashable], list[str]] | None = None) -> list:
    """Return ``nodes`` in an order in which every node comes after all nodes with edges into it.

    ``adjacency[n]`` lists the nodes that ``n`` feeds. ``describe_edge(a, b)`` returns the hops of
    the edge ``a → b`` for a loop message (e.g. ``["a.y", "b.u"]``); by default the node names.
    Raises :class:`AlgebraicLoopError` naming the loop. The search is iterative, so a long chain of
    blocks cannot overflow Python's recursion limit; the order is the one of fig 21.
    """
    if describe_edge is None:
        def describe_edge(a, b):
            return [str(a), str(b)]
    state = {n: _UNVISITED for n in nodes}
    stack: list = []
    for root in nodes:
        if state[root] != _UNVISITED:
            continue
        # Each frame: (node, iterator over its successors). ``path`` mirrors the frames.
        path = [root]
        frames = [iter(adjacency.get(root, ()))]
        state[root] = _ON_PATH
        while frames:
            node = path[-1]
            for succ in frames[-1]:
                if succ not in state:
                    continue  # an edge into a node outside the sorted set (a state breaks it)
                if state[succ] == _ON_PATH:
                    loop = path[path.index(succ):] + [succ]
                    hops: list[str] = []
                    for a, b in zip(loop, loop[1:]):
                        hops.extend(describe_edge(a, b))
                    raise AlgebraicLoopError(hops)
                if state[succ] == _UNVISITED:
                    state[succ] = _ON_PATH
                    path.append(succ)
                    frames.append(iter(adjacency.get(succ, ())))
                    break
            else:
                frames.pop()
                path.pop()
                state[node] = _DONE
                stack.append(node)
    stack.reverse()
    return stack
