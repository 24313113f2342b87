# Cruise at 80 km/h over road 1's hills (2.4 km, config/roads/road1.yaml), for the assignment
# config/assignments/road1_hold_80kmh.yaml. Schema eco_sim.config.scenario.Scenario.
name: 80 km/h over road 1
description: >
  Table 3 vehicle, base gears, the hills of road 1 (down 30 m, up 42 m). Starts at 80 km/h in
  fifth gear with the clutch locked; the external driver (a controller on /driver/pedal_demand)
  holds the speed. No scheduled inputs; run it with `sim --lockstep`. 100 s at 80 km/h is 2.22 km,
  within the road's 2.4 km.

vehicle: ../vehicles/eco_academy_table3.yaml     # file reference, relative to this file
road: ../roads/road1.yaml                     # 2.4 km of hills

initial:
  speed_m_s: 22.22222222222222  # xdot(0): 80 km/h
  position_m: 0.0             # x(0): start of the road
  gear: 5                     # i_G(0): top gear (G = 2.37: 2515 rev/min at 80 km/h)
  clutch_locked: true         # engine speed follows G * wheel speed from the start
  engine_speed_rad_s: null    # omega_e(0): G * xdot(0) / r with the clutch locked

duration_s: 100.0             # simulated time [s]
step_s: 0.005                 # step h [s]: 5 ms, the default (config/scenarios/validation/convergence.yaml)
substeps: 1                   # RK4 sub-steps per step
output_decimation: 2          # headless runs write every 2nd step (100 Hz)

inputs:                       # none scheduled: the external driver drives
  throttle: 0.0               # alpha_in [-]: zero unless the external driver sets it
  brake: 0.0                  # beta [-]: zero unless the external driver sets it
  clutch: null                # gamma: null = the vehicle controller drives the clutch
