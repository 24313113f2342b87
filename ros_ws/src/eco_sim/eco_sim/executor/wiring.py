"""One core diagram from the components' declared topics (no ROS needed here).

Every component declares which topic field feeds each of its block inputs, and which block output
each field of its own topics carries. :func:`build_component_diagram`

1. adds every component's blocks to one :class:`~eco_sim.framework.diagram.DiagramBuilder`;
2. collects the writer of every topic — a topic declared by two components is a
   :class:`~eco_sim.errors.DiagramError` naming both;
3. connects each declared input to the signal behind the topic field (a field that echoes one of
   its writer's inputs resolves, through that input's own declaration, to the output that feeds
   it), and each component's internal connections;
4. builds the diagram: unconnected inputs and algebraic loops fail there, with the framework's
   messages (:class:`~eco_sim.errors.AlgebraicLoopError` lists the ``block.port`` path).

So the update order is the framework's topological sort over the same blocks and signals as the
headless run, and in-process hand-over within a step is by signal index, without DDS.
"""

from __future__ import annotations

from eco_sim.errors import DiagramError
from eco_sim.framework.diagram import DiagramBuilder


def _writers(components):
    writers = {}
    for c in components:
        for out in c.outputs:
            if out.topic in writers:
                other = writers[out.topic][0]
                raise DiagramError(f"topic '{out.topic}' has two writers: node '{_name(other)}' "
                                   f"and node '{_name(c)}' (one topic, one writer)")
            writers[out.topic] = (c, out)
    return writers


def _name(c) -> str:
    get = getattr(c, "get_name", None)
    return get() if get is not None else getattr(c, "name", type(c).__name__)


class _Resolver:
    def __init__(self, components, blocks):
        self.components = components
        self.blocks = blocks                   # name -> (block, component)
        self.writers = _writers(components)

    def declared_input(self, ref: str):
        block, _, port = ref.partition(".")
        _, comp = self.blocks[block]
        if ref in comp.inputs:
            return ("topic",) + tuple(comp.inputs[ref])
        if ref in comp.internal:
            return ("internal", comp.internal[ref])
        return None

    def signal(self, ref: str, via: str, depth: int = 0) -> str:
        """The block output behind ``ref`` ('block.port', an output or an echoed input)."""
        if depth > len(self.blocks) + 2:
            raise DiagramError(f"{via}: echo fields form a cycle at '{ref}'")
        block, sep, port = ref.partition(".")
        if not sep or block not in self.blocks:
            raise DiagramError(f"{via}: '{ref}' names no block of any component "
                               f"(blocks: {', '.join(sorted(self.blocks))})")
        b, _ = self.blocks[block]
        if port in b.output_ports:
            return ref
        if port in b.input_ports:
            d = self.declared_input(ref)
            if d is None:
                raise DiagramError(f"{via}: echoes input '{ref}', which its node does not declare")
            if d[0] == "internal":
                return self.signal(d[1], via, depth + 1)
            return self.field(d[1], d[2], f"{via} -> {ref}", depth + 1)
        raise DiagramError(f"{via}: block '{block}' has no port '{port}' "
                           f"(outputs: {', '.join(b.output_ports)}; "
                           f"inputs: {', '.join(b.input_ports) or 'none'})")

    def field(self, topic: str, msg_field: str, via: str, depth: int = 0) -> str:
        w = self.writers.get(topic)
        if w is None:
            raise DiagramError(f"{via}: reads topic '{topic}', which no node writes (written: "
                               f"{', '.join(sorted(self.writers))})")
        comp, out = w
        if msg_field not in out.fields:
            raise DiagramError(f"{via}: topic '{topic}' ({out.msg_type.__name__}, written by "
                               f"node '{_name(comp)}') carries no field '{msg_field}' "
                               f"(fields: {', '.join(out.fields)})")
        ref, scale = out.binding(msg_field)
        if scale != 1.0:
            raise DiagramError(f"{via}: field '{msg_field}' of '{topic}' is '{ref}' scaled by "
                               f"{scale:g}; a block input must read an unscaled field")
        return self.signal(ref, f"{via} <- {topic}.{msg_field}", depth + 1)


def driver_inputs(driver_block, components) -> dict:
    """Inputs of a driver block (a shift rule's engine speed): the one topic field of the same
    name that carries a block output of its writer."""
    writers = _writers(components)
    outputs = {}
    for c in components:
        for blk in getattr(c, "_built_blocks", ()):
            outputs[blk.name] = blk
    found = {}
    for port in driver_block.input_ports:
        hits = []
        for topic, (comp, out) in writers.items():
            if port in out.fields:
                ref, scale = out.binding(port)
                block, _, p = ref.partition(".")
                blk = outputs.get(block)
                if scale == 1.0 and blk is not None and p in blk.output_ports:
                    hits.append((topic, port))
        if len(hits) != 1:
            raise DiagramError(f"driver input '{driver_block.name}.{port}': expected one topic "
                               f"field '{port}' carrying a block output, found "
                               f"{', '.join(t for t, _ in hits) or 'none'}")
        found[f"{driver_block.name}.{port}"] = hits[0]
    return found


def build_component_diagram(components, vehicle, road, engine_map):
    """Build the one diagram of all ``components`` (see the module docstring)."""
    b = DiagramBuilder()
    blocks = {}
    for c in components:
        c._built_blocks = c.blocks(vehicle, road, engine_map)
        for blk in c._built_blocks:
            if blk.name in blocks:
                raise DiagramError(f"block '{blk.name}' is contributed by node "
                                   f"'{_name(blocks[blk.name][1])}' and node '{_name(c)}'")
            b.add(blk)
            blocks[blk.name] = (blk, c)
    for c in components:
        drv = getattr(c, "driver_block", None)
        if drv is not None and drv.input_ports:
            c.inputs = driver_inputs(drv, components)
    r = _Resolver(components, blocks)
    for c in components:
        for dst, (topic, msg_field) in c.inputs.items():
            src = r.field(topic, msg_field, f"node '{_name(c)}' input '{dst}'")
            b.connect(src, dst)
        for dst, src in c.internal.items():
            b.connect(r.signal(src, f"node '{_name(c)}' internal '{dst}'"), dst)
    diagram = b.build()
    resolve = lambda ref: diagram.signal_index(r.signal(ref, "publication"))  # noqa: E731
    return diagram, resolve
