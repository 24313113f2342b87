"""Road node: the piecewise-linear road (§5.7) as one component.

Block ``road`` (:class:`~eco_sim.models.road.RoadBlock`). Parameters ``road.x_m``, ``road.y_m``,
``road.z_m`` (RoadParams: the polyline's vertices, m).

=====================  ============================
in  road.position_m      /vehicle/state position_m
out /road/state          eco_msgs/RoadState
=====================  ============================
"""

from eco_msgs.msg import RoadState

from eco_sim.models.parameters import RoadParams
from eco_sim.models.road import RoadBlock
from eco_sim.nodes.component import Component, TopicOutput


class RoadNode(Component):
    sections = {"road": RoadParams}
    inputs = {"road.position_m": ("/vehicle/state", "position_m")}
    outputs = (TopicOutput("/road/state", RoadState, {
        "position_m": "road.position_m",
        "gradient_rad": "road.gradient_rad",
        "point.x": "road.road_x_m",
        "point.y": "road.road_y_m",
        "point.z": "road.road_z_m",
    }),)

    def __init__(self, defaults, **kw):
        super().__init__("road", defaults, **kw)

    def blocks(self, vehicle, road, engine_map):
        return [RoadBlock("road", road)]
