# 1-D vehicle body dynamics state (x forward along the road, REP 103).

std_msgs/Header header     # stamp = sim-clock time of this state [s, ns]; frame_id unused
uint64 step                # sim step index [1]

float64 position_m         # distance travelled along the road x [m]
float64 speed_m_s          # longitudinal speed ẋ [m/s]
float64 acceleration_m_s2  # longitudinal acceleration ẍ [m/s^2]
float64 gravity_force_n    # grade force along the road, m·g·sin(θ), + = opposing forward motion [N]
float64 aero_force_n       # aerodynamic drag force, + = opposing forward motion [N]
float64 rolling_force_n    # rolling resistance force, + = opposing forward motion [N]
