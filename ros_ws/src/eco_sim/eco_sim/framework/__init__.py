"""Block-diagram framework (report §6): blocks, diagrams, contexts and the fixed-step simulator.

Nothing here imports ROS or any vehicle model; see ``block.py`` for the block kinds,
``diagram.py`` for wiring and ordering, ``simulator.py`` for the update algorithm.
"""

from eco_sim.framework.block import (Block, DynamicBlock, FunctionBlock, SinkBlock, SourceBlock,
                                     Witness)
from eco_sim.framework.context import Context, EventRecord
from eco_sim.framework.diagram import Diagram, DiagramBuilder
from eco_sim.framework.simulator import Simulator, rk4_step

__all__ = ["Block", "SourceBlock", "DynamicBlock", "FunctionBlock", "SinkBlock", "Witness",
           "Context", "EventRecord", "Diagram", "DiagramBuilder", "Simulator", "rk4_step"]
