# Pull-away from rest to ~15 m/s with two up-shifts, for the step-size study (convergence.yaml).
# Gears change on a time schedule (on every step grid), so the study measures integration error,
# not a shift rule deciding one step earlier or later. Schema: eco_sim.config.scenario.Scenario.
name: pull-away for the step-size study
description: >
  Table 3 vehicle, base gears: 0.6 throttle from rest with the launch clutch, 2nd at 5 s, 3rd at
  10 s, about 15 m/s at 15 s.

vehicle: ../../vehicles/eco_academy_table3.yaml   # Table 3 vehicle, base gear set
road: ../../roads/flat.yaml                       # straight and level

initial:
  speed_m_s: 0.0              # [xdot(0)] at rest
  gear: 1                     # [i_G(0)] first gear, clutch open; the launch controller closes it
  engine_speed_rad_s: 200.0   # [omega_e(0)] ~1910 rev/min

duration_s: 15.0              # simulated time [s]
step_s: 0.001                 # step h [s]; the study replaces it
output_decimation: 10         # record every 10 ms

inputs:
  throttle:                   # [alpha_in] ramp to 0.6 over 1 s, then held
    interpolation: linear
    points: [[0.0, 0.0], [1.0, 0.6]]
  gear:                       # [i_G] 1, then 2 at 5 s and 3 at 10 s
    points: [[0.0, 1], [5.0, 2], [10.0, 3]]
