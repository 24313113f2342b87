# Realistic preset: a compact petrol hatchback of 1.37 t with a 1.6 L 84 kW engine and a 5-speed
# manual gearbox, the car a student drives every day (UDDS about 6 L/100 km). Beside it, report.yaml
# is the report's Table 3 car. Schema: eco_sim.models.parameters.VehicleParams; SI units in the key
# names, [report symbol] before each value. Every value names its source:
#  [PHEM] PHEMlight 5 PC_EU4_G (TU Graz / HBEFA average Euro 4 petrol car, shipped with Eclipse
#         SUMO, data/emissions/PHEMlight5/PC_EU4_G.PHEMLight.veh; values copied in SOURCE.md);
#  [VW]   Volkswagen press release on the Golf 8 (2019): Cd 0.275, frontal area 2.21 m^2;
#  [EU]   Regulation (EU) 2020/740 tyre label; [Hey] Heywood 1988; [cal] calibrated here (see
#         ../engines/models/hatchback_1l6.yaml); "report" = the report's value, kept.

# 1.6 L NA petrol, brake-torque map, cut-off, idle control, stall, accessory load.
engine: ../engines/hatchback_1l6_petrol.yaml

clutch:
  # [T_cl,max] clutch capacity with the pedal up: 1.6 x the engine's 153 N m peak torque (dry
  # single-plate clutches are sized 1.3-1.8 x peak engine torque).
  peak_torque_nm: 250.0

# [G] overall ratios of the 5 gears, [PHEM] gearbox x axle ratio.
gearbox: ../gearsets/hatchback_5speed.yaml

wheel:
  # [I_w] wheel-side inertia at wheel speed: [PHEM] RedMassWheel 38.8 kg (the wheels' rotating
  # mass as an equivalent mass) x r^2 = 38.8 x 0.3032^2.
  inertia_kg_m2: 3.567
  # [b_w] wheel-side viscous friction (bearings, gearbox churning): report.
  viscous_friction_nm_s_rad: 0.1

# Magic Formula tyre on [PHEM]'s 0.6064 m wheel.
tyre: ../tyres/hatchback_205_55r16.yaml

brake:
  # [T_brake,max] brake torque at the (one, lumped) driven wheel with the pedal down: enough for
  # 1 g, m g r = 1373 x 9.81 x 0.3032 = 4085 N m.
  peak_torque_nm: 4000.0

body:
  # [m] test mass: [PHEM] Mass 1193.7 kg + Loading 179.7 kg (driver and load).
  mass_kg: 1373.4
  # [A] frontal area of a current compact hatchback: VW Golf 8, 2.21 m^2 (Volkswagen press
  # release, 2019). ([PHEM]'s 2000s average car: 2.12 m^2.)
  frontal_area_m2: 2.21
  # [C_d] drag coefficient: VW Golf 8, 0.275 (Volkswagen press release, 2019; Golf 7: 0.30).
  # ([PHEM]'s 2000s average car: 0.3745.)
  drag_coefficient: 0.275
  # [C_RR] rolling resistance: [PHEM] Fr0 = 0.0095 (its speed term Fr1 is left out: eq 10 has a
  # constant C_RR); [EU] label class C-D tyres are 0.0078-0.0105.
  rolling_resistance_coefficient: 0.0095
  # [rho] ambient air density (ISA sea level), as the report's car.
  air_density_kg_m3: 1.225
  # [g] acceleration due to gravity.
  gravity_m_s2: 9.81
  # [x(0)] arc length along the road at the start; a scenario's `initial.position_m` replaces it.
  initial_position_m: 0.0
  # [xdot(0)] speed at the start; a scenario's `initial.speed_m_s` replaces it.
  initial_speed_m_s: 0.0

controller:
  # [gamma_0] clutch pedal position at the start of a launch: 25 N m with this clutch (the report's
  # 0.2 with its 1000 N m clutch is 200 N m, more than this engine's peak torque) [cal].
  launch_clutch_start: 0.1
  # [omega_thr] clutch-plate speed at which the launch clutch is fully up, and above which it stays
  # closed with the throttle released (engine braking, fuel cut-off): 1430 rev/min, above the
  # engine's idle speed so that a launch locks the clutch with the engine above idle [cal].
  launch_threshold_speed_rad_s: 150.0
  # [tau_trig] time over which throttle and clutch return after a gear change: report.
  gear_change_time_s: 1.0
  # [alpha_min] throttle above which the controller lets the clutch in from rest: report.
  pull_away_min_throttle: 0.02

accessory:
  # [P_acc] alternator (electrical base load of a current car 250-500 W at an alternator
  # efficiency of 0.55-0.65) and no air conditioning: 700 W from the crankshaft while the engine
  # runs. [PHEM]'s Pauxnorm = 0.015 P_rated = 1.26 kW includes air conditioning in summer [cal].
  power_w: 700.0
  # [omega_acc] engine speed from which the load takes its full power: half the idle speed
  # (83.57 rad/s), so the idle controller holds idle with the whole load [rad/s] [cal].
  full_power_speed_rad_s: 41.785
