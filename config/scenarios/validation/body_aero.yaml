# Report §8.3, second vehicle-dynamics test (fig 29): aerodynamic drag alone. 10 kN for 200 s, then
# none, flat road, no rolling resistance, five drag levels rho A C_d = 0.25 .. 4 kg/m.
# Schema: eco_sim.validation.schemas.BodyTestScenario. SI units, in the key names; [report symbol].
name: "§8.3 vehicle dynamics: aerodynamic drag"
description: >
  Every trace starts with the same acceleration F/m (no drag at rest), reaches the terminal speed
  of eq 24, and decelerates at F/m when the force is removed.

body:
  mass_kg: 1500.0                       # [m] (§8.3: 1500 kg)
  frontal_area_m2: 1.0                  # [A] swept below; with rho = C_d = 1, rho A C_d = A
  drag_coefficient: 1.0                 # [C_d] 1, so that the sweep value is the product rho A C_d
  rolling_resistance_coefficient: 0.0   # [C_RR] none: drag is the only resistance (§8.3)
  air_density_kg_m3: 1.0                # [rho] 1, see above
  gravity_m_s2: 9.81                    # [g]
  initial_position_m: 0.0               # [x(0)]
  initial_speed_m_s: 0.0                # [xdot(0)] from rest
sweep:
  parameter: frontal_area_m2            # rho A C_d [kg/m] (§8.3: 0.25, 0.5, 1, 2, 4)
  values: [0.25, 0.5, 1.0, 2.0, 4.0]

tyre_force_n:                           # [F_w] 10 kN for 200 s, then 0
  points: [[0.0, 10000.0], [200.0, 0.0]]
gradient_rad: 0.0                       # [theta] flat road

duration_s: 400.0                       # simulated time [s]
step_s: 0.02                            # step h [s]
output_decimation: 5                    # record every 0.1 s
