# Pull away from rest on the flat road, shifting up with a simple rev rule, then brake to rest.
# Shows every part of a scenario; schema eco_sim.config.scenario.Scenario (see config/README.md).
name: pull-away on the flat
description: >
  Table 3 vehicle, base gears. Half throttle from rest with the launch clutch, automatic up-shifts at
  3000 rev/min, throttle off at 40 s and full brake from 45 s until the car stands still.

vehicle: ../vehicles/eco_academy_table3.yaml     # file reference, relative to this file
road: ../roads/flat.yaml                      # straight and level, 20 km

initial:
  speed_m_s: 0.0              # xdot(0): at rest
  position_m: 0.0             # x(0): start of the road
  gear: 0                     # i_G(0): neutral; the shift rule selects first gear at once
  engine_speed_rad_s: 200.0   # omega_e(0): ~1910 rev/min, as in the original code
  clutch_locked: false        # clutch open; the vehicle controller lets it in (launch ramp, §5.6)

duration_s: 60.0              # simulated time [s]
step_s: 0.005                 # step h [s]: 5 ms, the default (config/scenarios/validation/convergence.yaml)
substeps: 1                   # RK4 sub-steps per step
output_decimation: 2          # write every 2nd step (100 Hz)

inputs:
  throttle:                   # alpha_in [-]: demand to the vehicle controller
    interpolation: linear     # ramps between the breakpoints
    points: [[0.0, 0.0], [1.0, 0.5], [40.0, 0.5], [41.0, 0.0]]   # [time_s, alpha_in]
  brake:                      # beta [-]: brake pedal, held between breakpoints
    points: [[0.0, 0.0], [45.0, 1.0]]   # [time_s, beta]: off, then full brake from 45 s
  clutch: null                # gamma: null = the vehicle controller drives the clutch
  shift:                      # automatic shift rule instead of a gear schedule
    up_rpm: 3000.0            # next gear at or above 3000 rev/min
    down_rpm: 1200.0          # gear below at or below 1200 rev/min
    min_gear: 1               # lowest gear used (the pull-away gear)
    max_gear: 5               # highest gear used (top gear of the base set)
