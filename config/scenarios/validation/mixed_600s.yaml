# A 600 s mixed drive for the benchmark and the step-size study: five 120 s cycles of pull-away,
# up-shifts, cruise, a second acceleration, coasting with down-shifts and braking to rest.
# Schema: eco_sim.config.scenario.Scenario. SI units, in the key names; [report symbol].
name: mixed 600 s drive
description: >
  Table 3 vehicle, base gears, automatic shifts (up at 3000, down at 1200 rev/min). Each 120 s
  cycle: 0.6 throttle from rest (0-20 s), cruise at 0.3 (22-45 s), 0.8 (47-55 s), cruise at 0.35
  (57-70 s), coast (71-75 s), brake at 0.6 from 75 s to rest, standing until the next cycle.

vehicle: ../../vehicles/eco_academy_table3.yaml   # Table 3 vehicle, base gear set
road: ../../roads/flat.yaml                       # straight and level, 20 km

initial:
  speed_m_s: 0.0              # [xdot(0)] at rest
  position_m: 0.0             # [x(0)] start of the road
  gear: 0                     # [i_G(0)] neutral; the shift rule selects first gear at once
  engine_speed_rad_s: 200.0   # [omega_e(0)] ~1910 rev/min, as in the original code

duration_s: 600.0             # simulated time [s]
step_s: 0.005                 # step h [s]: the default step (see convergence.yaml)
output_decimation: 20         # record every 0.1 s

inputs:
  throttle:                   # [alpha_in] demand to the vehicle controller, ramps between points
    interpolation: linear
    points: [[0, 0], [2, 0.6], [20, 0.6], [22, 0.3], [45, 0.3],
             [47, 0.8], [55, 0.8], [57, 0.35], [70, 0.35], [71, 0],
             [120, 0], [122, 0.6], [140, 0.6], [142, 0.3], [165, 0.3],
             [167, 0.8], [175, 0.8], [177, 0.35], [190, 0.35], [191, 0],
             [240, 0], [242, 0.6], [260, 0.6], [262, 0.3], [285, 0.3],
             [287, 0.8], [295, 0.8], [297, 0.35], [310, 0.35], [311, 0],
             [360, 0], [362, 0.6], [380, 0.6], [382, 0.3], [405, 0.3],
             [407, 0.8], [415, 0.8], [417, 0.35], [430, 0.35], [431, 0],
             [480, 0], [482, 0.6], [500, 0.6], [502, 0.3], [525, 0.3],
             [527, 0.8], [535, 0.8], [537, 0.35], [550, 0.35], [551, 0]]
  brake:                      # [beta] held between points: 0.6 from 75 s of each cycle to its end
    points: [[0, 0], [75, 0.6], [120, 0], [195, 0.6], [240, 0],
             [315, 0.6], [360, 0], [435, 0.6], [480, 0], [555, 0.6]]
  shift:                      # automatic shift rule
    up_rpm: 3000.0            # next gear at or above 3000 rev/min
    down_rpm: 1200.0          # gear below at or below 1200 rev/min
    min_gear: 1               # pull-away gear
    max_gear: 5               # top gear of the base set
