# Clutch and transmission subsystem state (two-state clutch: locked / unlocked).

std_msgs/Header header            # stamp = sim-clock time of this state [s, ns]; frame_id unused
uint64 step                       # sim step index [1]

bool clutch_locked                # true: clutch plates locked, drivetrain rigid; false: slipping [bool]
float64 clutch_pedal              # clutch pedal position γ applied, 0 = fully down, 1 = fully up [1]
int8 gear                         # engaged gear index i_G, 0 = neutral, 1..N forward [1]
float64 gear_ratio                # total transmission speed ratio G = ω_t / ω_w (0 in neutral) [1]
float64 engine_speed_rad_s        # engine side clutch plate (crankshaft) speed ω_e [rad/s]
float64 clutch_plate_speed_rad_s  # wheel side clutch plate speed ω_t = G·ω_w [rad/s]
float64 wheel_speed_rad_s         # wheel rotational speed ω_w [rad/s]
float64 clutch_torque_nm          # clutch torque capacity T_cl (friction torque when slipping) [N·m]
float64 exerted_torque_nm         # torque exerted on the clutch T_ex (eq 7 when locked) [N·m]
