# Eco Academy report, §8.4 first full-vehicle test: the vehicle of Table 3 with the base gear set
# of Table 2. Values the report does not state are those of its original code (marked "orig.").
# Schema: eco_sim.models.parameters.VehicleParams. SI units, in the key names; [report symbol].
# File references are relative to this file.

# Engine maps, I_e, b_e, fuel density: Table 3 has I_e = 1 kg m^2, b_e = 0.4 N m s/rad.
engine: ../engines/2l_turbo_gasoline.yaml

clutch:
  # [T_cl,max] torque the clutch transmits with the pedal fully up, gamma = 1 (orig. 1000 N m
  # in the gear-set test).
  peak_torque_nm: 1000.0

# [G] overall ratios of gears 1..5, Table 2 "Base".
gearbox: ../gearsets/base.yaml

wheel:
  # [I_w] inertia of transmission, shafts, axle and wheels, at wheel speed (Table 3).
  inertia_kg_m2: 2.0
  # [b_w] wheel-side coefficient of viscous friction (Table 3).
  viscous_friction_nm_s_rad: 0.1

tyre:
  # [r] rolling radius of the driven wheels (orig. 0.2 m).
  radius_m: 0.2
  # [B] Magic Formula stiffness factor (eq 8; §5.4 gives B = 10).
  magic_formula_b: 10.0
  # [C] Magic Formula shape factor (eq 8; §5.4: 1.9).
  magic_formula_c: 1.9
  # [D] Magic Formula peak factor, the peak friction coefficient (eq 8; §5.4: 1).
  magic_formula_d: 1.0
  # [E] Magic Formula curvature factor (eq 8; §5.4: 0.97).
  magic_formula_e: 0.97
  # [F_z/(m g)] share of the weight on the driven tyres (orig. m g/2; the report says m g).
  normal_force_weight_share: 0.5
  # [xdot_th] speed below which eq 9 uses its regularised form (orig. 0.001 m/s).
  slip_threshold_m_s: 0.001
  # [sigma] relaxation length of the transient-slip tyre, stable near standstill (not in the report).
  relaxation_length_m: 0.3
  # [c_low] damping on the slip velocity near standstill, transient model (not in the report).
  low_speed_damping_n_s_m: 4000.0
  # [v_low] vehicle speed at which that damping has faded out (not in the report).
  low_speed_damping_fade_m_s: 6.0
  # [tau_d] time constant of the slip-velocity filter of the damping term (not in the report).
  damping_filter_time_s: 0.004
  # slip model: 'transient' (relaxation length, default) or 'steady' (the report's eq 9).
  model: transient

brake:
  # [T_brake,max] brake torque at the wheel with the pedal fully down, beta = 1 (orig. 1000 N m).
  peak_torque_nm: 1000.0

body:
  # [m] vehicle mass (Table 3).
  mass_kg: 1500.0
  # [A] frontal area (Table 3).
  frontal_area_m2: 3.0
  # [C_d] aerodynamic drag coefficient (Table 3).
  drag_coefficient: 0.3
  # [C_RR] coefficient of rolling resistance (Table 3).
  rolling_resistance_coefficient: 0.015
  # [rho] ambient air density (ISA sea level; the report gives only the product rho A C_d in §8.3).
  air_density_kg_m3: 1.225
  # [g] acceleration due to gravity.
  gravity_m_s2: 9.81
  # [x(0)] arc length along the road at the start; a scenario's `initial.position_m` replaces it.
  initial_position_m: 0.0
  # [xdot(0)] speed at the start; a scenario's `initial.speed_m_s` replaces it.
  initial_speed_m_s: 0.0

controller:
  # [gamma_0] clutch pedal position at the start of a launch from rest (§5.6; orig. 0.2).
  launch_clutch_start: 0.2
  # [omega_thr] clutch-plate speed at which the launch clutch is fully up (fig 13; orig. 100 rad/s).
  launch_threshold_speed_rad_s: 100.0
  # [tau_trig] time over which throttle and clutch return after a gear change (fig 14; orig. 1 s).
  gear_change_time_s: 1.0
  # [alpha_min] throttle above which the controller lets the clutch in from rest (orig. 0.02).
  pull_away_min_throttle: 0.02
