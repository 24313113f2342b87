# A straight uphill road of 10 % grade: rise/run = 0.1, gradient theta = atan(0.1) = 0.0997 rad
# (5.71 deg), 5 km long and 500 m high. Not from the report: used for the braked-on-a-slope and
# hill-start cases (a car held by its brake must stay put). Schema eco_sim.models.parameters.RoadParams.
# x forward, y left, z up (elevation), all in m.

# [P_x] x coordinate of each vertex, m.
x_m: [0.0, 5000.0]
# [P_y] y coordinate (lateral) of each vertex, m.
y_m: [0.0, 0.0]
# [P_z] z coordinate (elevation) of each vertex, m: z = 0.1 x.
z_m: [0.0, 500.0]
