"""Road (§5.7, fig 16): a piecewise-linear 3-D polyline, queried by arc length.

Vertices P_i = (x_i, y_i, z_i) in metres (x forward, y left, z up). Segment i runs from P_i to
P_{i+1}, with 3-D length L_i and the constant gradient θ_i = atan2(Δz_i, √(Δx_i² + Δy_i²)).
Eq 13 done right: the arc length at the *start* of segment i is S_i = Σ_{j<i} L_j (S_0 = 0), so the
vehicle position s (arc length along the road) falls in the segment i with S_i ≤ s < S_{i+1}, found
by bisection. (The original was off by one segment here, so on unequal segments the gradient
switched at the wrong place, and a two-vertex road hung it.) The 3-D point is interpolated
between the segment's ends (the original returned only (x, z)).

Beyond the ends the road goes on straight: past the last vertex along the last segment's line,
with its gradient, before the first vertex (a negative position) along the first segment's line.
The point extrapolates along that line, so that elevation and gradient stay consistent (the
potential energy the car gains is m g Δz whatever its position). Nothing stops there: a run lasts
its ``duration_s``; ``eco-sim run`` says when the car passed the road's end and how far beyond it
it drove (:meth:`Road.beyond_end_m`), and the ROS sim logs it once and shows it in /diagnostics.
"""

from __future__ import annotations

import math
from bisect import bisect_right

from eco_sim.errors import ConfigError
from eco_sim.framework.block import FunctionBlock


class Road:
    """A piecewise-linear road through at least two distinct vertices."""

    def __init__(self, x_m, y_m, z_m, source: str = "<road>"):
        self.source = str(source)
        xs, ys, zs = (self._coords(v, n) for v, n in ((x_m, "x"), (y_m, "y"), (z_m, "z")))
        if not (len(xs) == len(ys) == len(zs)):
            raise ConfigError(self.source, "x/y/z", (len(xs), len(ys), len(zs)),
                              "coordinate lists of equal length")
        if len(xs) < 2:
            raise ConfigError(self.source, "x", list(xs), "at least two vertices")
        self.vertices = tuple(zip(xs, ys, zs))
        lengths, gradients, starts = [], [], [0.0]
        for i in range(len(xs) - 1):
            dx, dy, dz = xs[i + 1] - xs[i], ys[i + 1] - ys[i], zs[i + 1] - zs[i]
            length = math.sqrt(dx * dx + dy * dy + dz * dz)
            if not length > 0.0:
                raise ConfigError(self.source, f"vertex {i + 1}", self.vertices[i + 1],
                                  f"a point distinct from vertex {i} {self.vertices[i]} "
                                  "(zero-length segment)")
            lengths.append(length)
            gradients.append(math.atan2(dz, math.hypot(dx, dy)))
            starts.append(starts[-1] + length)
        self.segment_lengths_m = tuple(lengths)
        self.segment_gradients_rad = tuple(gradients)
        self.segment_starts_m = tuple(starts[:-1])     # S_i, eq 13
        self.length_m = starts[-1]
        self._starts = tuple(starts[:-1])

    def _coords(self, values, name: str) -> tuple[float, ...]:
        try:
            values = list(values)
        except TypeError:
            raise ConfigError(self.source, name, values, "a list of numbers") from None
        out = []
        for i, v in enumerate(values):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ConfigError(self.source, f"{name}[{i}] (vertex {i})", v, "a finite number [m]")
            out.append(float(v))
        return tuple(out)

    @classmethod
    def from_params(cls, params, source: str = "<road>") -> "Road":
        """From :class:`~eco_sim.models.parameters.RoadParams`."""
        return cls(params.x_m, params.y_m, params.z_m, source=source)

    @classmethod
    def from_json(cls, path) -> "Road":
        """From a seed-format JSON file with keys x, y, z (m)."""
        import json
        from pathlib import Path
        path = Path(path)
        try:
            data = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError) as e:
            raise ConfigError(str(path), "-", None, f"a readable JSON road file ({e})") from None
        for key in ("x", "y", "z"):
            if key not in data:
                raise ConfigError(str(path), key, None, "the key to be present")
        return cls(data["x"], data["y"], data["z"], source=str(path))

    def segment_index(self, position_m: float) -> int:
        """Index i of the segment with S_i ≤ s < S_{i+1}, clamped to 0..N-1."""
        i = bisect_right(self._starts, position_m) - 1
        return 0 if i < 0 else i

    def gradient_rad(self, position_m: float) -> float:
        return self.segment_gradients_rad[self.segment_index(position_m)]

    def point_m(self, position_m: float) -> tuple[float, float, float]:
        """3-D point at arc length ``position_m``; beyond the ends, on the end segments' lines."""
        return self._point_in(self.segment_index(position_m), position_m)

    def gradient_and_point(self, position_m: float) -> tuple[float, float, float, float]:
        """(θ, x, y, z): :meth:`gradient_rad` and :meth:`point_m`, with one segment search."""
        i = self.segment_index(position_m)
        return (self.segment_gradients_rad[i],) + self._point_in(i, position_m)

    def beyond_end_m(self, position_m: float) -> float:
        """How far ``position_m`` lies past the road's last vertex, m (0 on the road)."""
        return position_m - self.length_m if position_m > self.length_m else 0.0

    def _point_in(self, i: int, position_m: float) -> tuple[float, float, float]:
        # f < 0 before the first vertex (i = 0), f > 1 past the last (i = N-1): the line goes on
        f = (position_m - self._starts[i]) / self.segment_lengths_m[i]
        (x0, y0, z0), (x1, y1, z1) = self.vertices[i], self.vertices[i + 1]
        return (x0 + f * (x1 - x0), y0 + f * (y1 - y0), z0 + f * (z1 - z0))


class RoadBlock(FunctionBlock):
    """Road geometry at the vehicle position (§5.7, fig 16).

    ====================  ====  ===============================================
    port                  unit  meaning
    ====================  ====  ===============================================
    in  position_m          m   vehicle displacement x along the road (arc length)
    out gradient_rad       rad  θ of the segment containing x
    out road_x_m            m   3-D point P at x: forward coordinate
    out road_y_m            m   left coordinate
    out road_z_m            m   elevation
    rep orientation_y       -   y of the unit quaternion of the road's pitch at x (REP 103:
                                uphill is a negative rotation about y): sin(−θ/2)
    rep orientation_w       -   its w: cos(−θ/2)
    ====================  ====  ===============================================
    """

    input_ports = ("position_m",)
    output_ports = ("gradient_rad", "road_x_m", "road_y_m", "road_z_m")
    report_ports = ("orientation_y", "orientation_w")

    def __init__(self, name: str, road: Road):
        super().__init__(name)
        self.road = road

    def output(self, u):
        return self.road.gradient_and_point(u[0])

    def report(self, t_s, x, u, mode):
        half = -0.5 * self.road.gradient_rad(u[0])
        return (math.sin(half), math.cos(half))
