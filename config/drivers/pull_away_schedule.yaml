# Scripted driver: pull away, cruise, brake to rest. Schema: eco_driver.scripted.DriverSchedule;
# `inputs` is exactly a scenario's inputs section (see config/README.md). Times are sim seconds.
name: pull away, cruise, stop
duration_s: 40.0          # after 40 s the driver sends zero throttle, full brake
initial_gear: 1           # first gear from the start (the launch clutch pulls away)
top_gear: 5               # the base gear set has 5 gears
shift_hold_s: 1.0         # no automatic shift within 1 s of the last (tau_trig)
inputs:
  throttle:               # alpha_in [-]
    interpolation: linear
    points: [[0.0, 0.0], [1.0, 0.4], [20.0, 0.4], [21.0, 0.0]]
  brake:                  # beta [-], held between breakpoints
    points: [[0.0, 0.0], [25.0, 0.6]]
  clutch: null            # the vehicle controller drives the clutch
  shift:                  # up at 2500 rev/min, down at 1200
    up_rpm: 2500.0
    down_rpm: 1200.0
    min_gear: 1
    max_gear: 5
