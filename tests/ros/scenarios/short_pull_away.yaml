# Short pull-away for the ROS tests: launch in first gear, one up-shift, 3 s.
# Schema eco_sim.config.scenario.Scenario; vehicle and road as config/scenarios/pull_away_flat.yaml.
name: short pull-away (ROS tests)
description: Half throttle from rest with the launch clutch, up-shifts at 2500 rev/min, 3 s.
vehicle: ../../../config/vehicles/eco_academy_table3.yaml   # Table 3 vehicle, base gears
road: ../../../config/roads/flat.yaml                       # straight and level
initial:
  speed_m_s: 0.0              # xdot(0): at rest
  gear: 0                     # i_G(0): neutral; the shift rule selects first gear at once
  engine_speed_rad_s: 200.0   # omega_e(0)
duration_s: 3.0               # simulated time [s]
step_s: 0.001                 # step h [s]
substeps: 1                   # RK4 sub-steps per step
output_decimation: 20         # headless rows every 20 steps
inputs:
  throttle:                   # alpha_in [-]
    interpolation: linear
    points: [[0.0, 0.0], [0.5, 0.5]]   # [time_s, alpha_in]: ramp to half throttle
  brake: 0.0                  # beta [-]
  shift:                      # automatic shift rule
    up_rpm: 2500.0            # next gear at or above 2500 rev/min
    down_rpm: 1000.0          # gear below at or below 1000 rev/min
    min_gear: 1
    max_gear: 5
