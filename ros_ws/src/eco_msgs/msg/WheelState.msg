# Wheel, tyre (Magic Formula) and brake subsystem state.

std_msgs/Header header    # stamp = sim-clock time of this state [s, ns]; frame_id unused
uint64 step               # sim step index [1]

float64 wheel_speed_rad_s # wheel rotational speed ω_w [rad/s]
float64 vehicle_speed_m_s # vehicle longitudinal speed ẋ seen by the tyre [m/s]
float64 slip_ratio        # longitudinal slip ratio k, 0 = free rolling, > 0 = driving slip [1]
float64 tyre_force_n      # longitudinal tyre force on the vehicle F_x, + = forward [N]
float64 tyre_torque_nm    # reaction torque of the tyre force on the wheel (F_x · wheel radius) [N·m]
float64 brake_torque_nm   # brake torque on the wheel, opposing rotation [N·m]
float64 wheel_torque_nm   # net load torque from the wheel on the drivetrain T_w [N·m]
