# Step-size convergence study: each drive at every step, against a reference step 5x finer than
# the smallest. Errors are the largest differences on a common 10 ms grid.
# Schema: eco_sim.validation.schemas.ConvergenceStudy.
name: step-size convergence
description: >
  Error in speed, position, engine speed and fuel used against a 0.1 ms reference, for steps of
  0.5 to 10 ms; justifies the default step.

cases:
  pull_away:                       # 0 -> ~15 m/s with two up-shifts (time schedule)
    scenario: pull_away_convergence.yaml
    duration_s: 15.0               # the whole pull-away [s]
  mixed_drive:                     # first cycle of the 600 s drive: pull-away, shifts up and
    scenario: mixed_600s.yaml      #   down, cruise, braking to rest
    duration_s: 90.0               # up to standstill [s]
steps_s: [0.0005, 0.001, 0.002, 0.0025, 0.005, 0.01]  # steps compared [s]
reference_step_s: 0.0001                        # reference step [s]
sample_s: 0.01                                  # comparison grid [s]
default_step_s: 0.005                           # the default step, whose bounds are asserted [s]:
                                                #   the largest step above within every bound
bounds:                            # largest error allowed at the default step: what a student can
                                   # read off the dashboard and the fuel display
  speed_m_s: 0.25                  # [m/s] (~1 km/h)
  position_m: 1.0                  # [m]
  engine_speed_rad_s: 10.0         # [rad/s] (~100 rev/min)
  fuel_used_kg: 0.0005             # [kg] (0.5 g, ~0.7 mL)
