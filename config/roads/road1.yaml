# Road of the original game's Level 1: 2.4 km of hills, 25 vertices every 100 m.
# Vertices copied from seed/road1.json (see SOURCE.md); schema eco_sim.models.parameters.RoadParams.
# A piecewise-linear 3-D polyline (report §5.7): x forward, y left, z up (elevation), all in m.
# The vehicle's position is the arc length along it; each segment has a constant gradient.

# [P_x] x coordinate of each vertex, m.
x_m: [0.0, 100.0, 200.0, 300.0, 400.0, 500.0, 600.0, 700.0, 800.0, 900.0, 1000.0, 1100.0, 1200.0, 1300.0, 1400.0, 1500.0, 1600.0, 1700.0, 1800.0, 1900.0, 2000.0, 2100.0, 2200.0, 2300.0, 2400.0]
# [P_y] y coordinate (lateral) of each vertex, m.
y_m: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
# [P_z] z coordinate (elevation) of each vertex, m.
z_m: [0.0, -1.0, -4.0, -8.0, -10.0, -13.0, -14.0, -20.0, -27.0, -30.0, -30.5, -30.5, -28.0, -25.0, -20.0, -14.0, -6.0, -1.0, 3.0, 6.0, 11.0, 12.0, 12.0, 12.0, 12.0]
