# Engine subsystem state: the engine maps evaluated at the current speed and throttle.

std_msgs/Header header     # stamp = sim-clock time of this state [s, ns]; frame_id unused
uint64 step                # sim step index [1]

float64 engine_speed_rad_s # crankshaft rotational speed ω_e [rad/s]
float64 throttle           # throttle position α applied to the engine map (after the controller) [1]
float64 engine_torque_nm   # engine output torque T_e from the torque map [N·m]
float64 fuel_rate_g_s      # fuel mass flow rate from the fuel map [g/s]
float64 fuel_used_kg       # fuel mass used since the last reset [kg]
float64 fuel_used_l        # fuel volume used since the last reset (mass / fuel density) [L]
