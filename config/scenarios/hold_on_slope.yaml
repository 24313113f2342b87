# A car held by its brake on a 10 % slope must stay put: no creep, no chatter (stiction of brake and
# rolling resistance near rest). Schema eco_sim.config.scenario.Scenario (see config/README.md).
name: braked on a 10 % slope
description: >
  Table 3 vehicle in neutral on a 10 % grade, full brake for 20 s, then released for 5 s.

vehicle: ../vehicles/eco_academy_table3.yaml   # Table 3 vehicle, base gears
road: ../roads/slope_10pct.yaml                # straight 10 % uphill grade

initial:
  speed_m_s: 0.0              # xdot(0): at rest
  position_m: 100.0           # x(0): 100 m up the slope
  gear: 0                     # neutral: the clutch is held open by the controller
  engine_speed_rad_s: 78.54   # omega_e(0): idle, 31.416 N m / b_e (750 rev/min)

duration_s: 25.0              # simulated time [s]
step_s: 0.005                 # step h [s]: 5 ms, the default (config/scenarios/validation/convergence.yaml)
output_decimation: 2          # write every 2nd step (100 Hz)

inputs:
  throttle: 0.0               # alpha_in: constant 0
  brake:                      # beta: full brake, released at 20 s
    points: [[0.0, 1.0], [20.0, 0.0]]   # [time_s, beta]: 1 from 0 s, 0 from 20 s
  gear: 0                     # i_G: neutral throughout
