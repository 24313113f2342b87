# Drive-cycle follower gains and shift points. Schema: eco_driver.cycle_follower.FollowerGains.
# The follower asks for a wheel force m_eff (a_ref + kp e + ki ∫e) + road load (see its docstring).
kp_per_s: 1.0             # k_p [1/s]: 1 m/s of speed error asks for 1 m/s^2 extra
ki_per_s2: 0.2            # k_i [1/s^2]: removes the steady error left by the road-load model
integral_limit_m: 5.0     # |∫e dt| [m] clamped here (anti-windup)
preview_s: 0.5            # t_p [s]: the feed-forward looks 0.5 s ahead (pedal and clutch lag)
feedforward: true         # use the trace's acceleration and the road load
up_rpm: 2500.0            # up-shift at 2500 rev/min (economical; 1666 rev/min after the shift)
down_rpm: 1200.0          # down-shift at 1200 rev/min
min_shift_interval_s: 1.5 # [s] no shift sooner than this after the last (tau_trig is 1 s)
stop_speed_m_s: 0.3       # [m/s] with the trace at 0, below this the car is held at rest
hold_brake: 0.5           # brake pedal that holds the car at rest
control_period_s: 0.1     # [s] one pedal command per 0.1 s of sim time (10 Hz)
