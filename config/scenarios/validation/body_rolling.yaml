# Report §8.3, third vehicle-dynamics test (fig 30): rolling resistance alone. From 40 m/s with no
# tyre force, flat road, no drag, g = 10 m/s^2, five rolling-resistance coefficients.
# Schema: eco_sim.validation.schemas.BodyTestScenario. SI units, in the key names; [report symbol].
name: "§8.3 vehicle dynamics: rolling resistance"
description: >
  Constant deceleration C_RR g until the car stops at 40/(C_RR g); it stays at rest and does not
  reverse (rolling resistance is Coulomb friction with stiction here).

body:
  mass_kg: 1000.0                       # [m] (§8.3: 1000 kg)
  frontal_area_m2: 0.0                  # [A] no drag: rho A C_d = 0 (§8.3)
  drag_coefficient: 0.3                 # [C_d] irrelevant with A = 0
  rolling_resistance_coefficient: 0.01  # [C_RR] swept below
  air_density_kg_m3: 1.225              # [rho] irrelevant with A = 0
  gravity_m_s2: 10.0                    # [g] (§8.3: 10 m/s^2)
  initial_position_m: 0.0               # [x(0)]
  initial_speed_m_s: 40.0               # [xdot(0)] (§8.3: 40 m/s)
sweep:
  parameter: rolling_resistance_coefficient   # [C_RR] (§8.3: 0.01 .. 0.16, doubling)
  values: [0.01, 0.02, 0.04, 0.08, 0.16]

tyre_force_n: 0.0                       # [F_w] none
gradient_rad: 0.0                       # [theta] flat road

duration_s: 450.0                       # simulated time [s]: the slowest stops at 400 s
step_s: 0.05                            # step h [s]: constant right-hand side, stop located to 1 ns
output_decimation: 2                    # record every 0.1 s
