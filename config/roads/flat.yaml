# Flat road of the original game's FlatRoad level: two level segments, 20 km in all.
# Vertices copied from seed/flatRoad.json (see SOURCE.md); schema eco_sim.models.parameters.RoadParams.
# A piecewise-linear 3-D polyline (report §5.7): x forward, y left, z up (elevation), all in m.
# The vehicle's position is the arc length along it; each segment has a constant gradient.

# [P_x] x coordinate of each vertex, m.
x_m: [0.0, 10000.0, 20000.0]
# [P_y] y coordinate (lateral) of each vertex, m.
y_m: [0.0, 0.0, 0.0]
# [P_z] z coordinate (elevation) of each vertex, m.
z_m: [0.0, 0.0, 0.0]
