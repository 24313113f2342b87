# Eco Academy report, §8.4 second full-vehicle test (fuel efficiency against speed and gear): the
# vehicle of Table 5 with the six-speed gear set of Table 4. Every Table 5 value is written here;
# the parameters the report does not state (tyre, brake, clutch, controller, air density) are those
# of eco_academy_table3.yaml, which this file extends.
# Schema: eco_sim.models.parameters.VehicleParams. SI units, in the key names; [report symbol].
extends: eco_academy_table3.yaml

engine:
  # Engine maps and fuel density as in ../engines/2l_turbo_gasoline.yaml, with Table 5's inertia:
  extends: ../engines/2l_turbo_gasoline.yaml
  # [I_e] moment of inertia of crankshaft and flywheel (Table 5).
  inertia_kg_m2: 0.1
  # [b_e] crankshaft coefficient of viscous friction (Table 5).
  viscous_friction_nm_s_rad: 0.4

# [G] overall ratios of gears 1..6 (Table 4).
gearbox: ../gearsets/fuel_test.yaml

wheel:
  # [I_w] inertia of transmission, shafts, axle and wheels, at wheel speed (Table 5).
  inertia_kg_m2: 3.0
  # [b_w] wheel-side coefficient of viscous friction (Table 5).
  viscous_friction_nm_s_rad: 0.05

body:
  # [m] vehicle mass (Table 5).
  mass_kg: 1200.0
  # [A] frontal area (Table 5).
  frontal_area_m2: 2.0
  # [C_d] aerodynamic drag coefficient (Table 5).
  drag_coefficient: 0.3
  # [C_RR] coefficient of rolling resistance (Table 5).
  rolling_resistance_coefficient: 0.015
