# Report §8.3, fourth vehicle-dynamics test (fig 31): gravity alone. Downhill 0.1 rad for 20 s,
# level for 20 s, uphill 0.1 rad after; from 80 s a tyre force m g sin(0.1) balances gravity.
# Schema: eco_sim.validation.schemas.BodyTestScenario. SI units, in the key names; [report symbol].
name: "§8.3 vehicle dynamics: gravity"
description: >
  Constant acceleration downhill, none on the level, constant deceleration uphill: the car is back
  at rest at 60 s (energy conserved), rolls back, and stops accelerating when the balancing tyre
  force is applied at 80 s.

body:
  mass_kg: 1000.0                       # [m] (§8.3: 1000 kg)
  frontal_area_m2: 0.0                  # [A] no drag: rho A C_d = 0 (§8.3)
  drag_coefficient: 0.3                 # [C_d] irrelevant with A = 0
  rolling_resistance_coefficient: 0.0   # [C_RR] none (§8.3)
  air_density_kg_m3: 1.225              # [rho] irrelevant with A = 0
  gravity_m_s2: 10.0                    # [g] (§8.3: 10 m/s^2)
  initial_position_m: 0.0               # [x(0)]
  initial_speed_m_s: 0.0                # [xdot(0)] at rest
sweep: null                             # one run

tyre_force_n:                           # [F_w] none, then m g sin(0.1) = 998.334166468 N from 80 s
  points: [[0.0, 0.0], [80.0, 998.3341664682815]]
gradient_rad:                           # [theta] -0.1 rad (downhill), 0, then +0.1 rad (uphill)
  points: [[0.0, -0.1], [20.0, 0.0], [40.0, 0.1]]

duration_s: 100.0                       # simulated time [s]
step_s: 0.01                            # step h [s]
output_decimation: 1                    # record every step
