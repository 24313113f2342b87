# The UDDS drive of `make run`: the cycle follower (eco-cycle-follower) drives the Table 3 car on the
# flat road through the ROS sim in lockstep. Schema eco_sim.config.scenario.Scenario.
name: UDDS drive on the flat
description: >
  Table 3 vehicle, base gears, flat road. Starts at rest in neutral with the clutch open; the
  external driver (the cycle follower on /driver/pedal_demand) selects first gear and follows the
  EPA Urban Dynamometer Driving Schedule (config/cycles/udds.csv, 1369 s, 11.99 km). No scheduled
  inputs; run it with `sim --lockstep` (or --external-driver), its own schedule is all zero.

vehicle: ../vehicles/eco_academy_table3.yaml     # file reference, relative to this file
road: ../roads/flat.yaml                      # straight and level, 20 km (UDDS drives 12 km)

initial:
  speed_m_s: 0.0              # xdot(0): at rest
  position_m: 0.0             # x(0): start of the road
  gear: 0                     # i_G(0): neutral; the follower asks for first gear at the launch
  engine_speed_rad_s: 200.0   # omega_e(0): ~1910 rev/min, as in pull_away_flat.yaml
  clutch_locked: false        # clutch open; the vehicle controller lets it in (launch ramp, §5.6)

duration_s: 1369.0            # simulated time [s]: the UDDS trace's length (last sample at 1369 s)
step_s: 0.005                 # step h [s]: 5 ms, the default (config/scenarios/validation/convergence.yaml)
substeps: 1                   # RK4 sub-steps per step
output_decimation: 2          # headless runs write every 2nd step (100 Hz)

inputs:                       # none scheduled: the external driver drives
  throttle: 0.0               # alpha_in [-]: zero unless the external driver sets it
  brake: 0.0                  # beta [-]: zero unless the external driver sets it
  clutch: null                # gamma: null = the vehicle controller drives the clutch
