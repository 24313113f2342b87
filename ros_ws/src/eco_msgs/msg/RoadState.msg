# Road subsystem output at the vehicle's position (piecewise-linear road profile).

std_msgs/Header header       # stamp = sim-clock time of this state [s, ns]; frame_id unused
uint64 step                  # sim step index [1]

float64 position_m           # distance along the road at which the road is evaluated [m]
float64 gradient_rad         # road gradient angle θ, + = uphill in the direction of travel [rad]
geometry_msgs/Point point    # road point: x = horizontal distance, y = 0, z = elevation [m]
