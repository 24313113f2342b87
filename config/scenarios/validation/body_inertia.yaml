# Report §8.3, first vehicle-dynamics test (fig 28): inertia. 10 kN of tyre force for 200 s, then
# none, on a flat road, for five vehicle masses.
# Schema: eco_sim.validation.schemas.BodyTestScenario. SI units, in the key names; [report symbol].
name: "§8.3 vehicle dynamics: inertia"
description: >
  Lighter vehicles accelerate faster, reach terminal speed sooner, and reach a higher one (less
  rolling resistance); after the force is removed drag slows them, the lighter ones faster.

body:
  mass_kg: 1500.0                       # [m] swept below
  frontal_area_m2: 2.5                  # [A] (§8.3: 2.5 m^2)
  drag_coefficient: 0.3                 # [C_d] (§8.3: 0.3)
  rolling_resistance_coefficient: 0.015 # [C_RR] (§8.3: 0.015)
  air_density_kg_m3: 1.225              # [rho] ISA sea level (not stated in §8.3)
  gravity_m_s2: 9.81                    # [g]
  initial_position_m: 0.0               # [x(0)]
  initial_speed_m_s: 0.0                # [xdot(0)] from rest
sweep:
  parameter: mass_kg                    # one run per mass [kg] (§8.3)
  values: [500.0, 1000.0, 1500.0, 2000.0, 2500.0]

tyre_force_n:                           # [F_w] 10 kN for 200 s, then 0
  points: [[0.0, 10000.0], [200.0, 0.0]]
gradient_rad: 0.0                       # [theta] flat road

duration_s: 400.0                       # simulated time [s]
step_s: 0.02                            # step h [s]: RK4 on a smooth ODE (time constants > 5 s)
output_decimation: 5                    # record every 0.1 s
