# Report §8.2: the clutch and transmission subsystem alone (fig 27). Engine torque and clutch pedal
# are prescribed; there is no wheel load (T_w = 0) and no brake.
# Schema: eco_sim.validation.schemas.ClutchTestScenario. SI units, in the key names; [report symbol].
name: "§8.2 clutch and transmission"
description: >
  Both sides spin down under viscous friction with the clutch open; at 5 s the pedal comes up, the
  slipping clutch pulls the plates together and they lock; engine torque from 20 s accelerates the
  locked drivetrain; at 30 s the pedal goes down and the clutch unlocks.

engine:
  inertia_kg_m2: 1.0              # [I_e] engine-side moment of inertia (§8.2: 1)
  viscous_friction_nm_s_rad: 0.05 # [b_e] engine-side viscous friction (§8.2: 0.05)
  initial_speed_rad_s: 100.0      # [omega_e(0)] engine speed at t = 0 (§8.2: 100 rad/s)
wheel:
  inertia_kg_m2: 1.0              # [I_w] wheel-side moment of inertia (§8.2: 1)
  viscous_friction_nm_s_rad: 0.05 # [b_w] wheel-side viscous friction (§8.2: 0.05)
clutch:
  peak_torque_nm: 10.0            # [T_cl,max] capacity with the pedal up (original code: 10 N m)
gearbox:
  gear_ratios: [2.0]              # [G] the one gear, omega_t = G omega_w (§8.2: 2)
  initial_gear: 1                 # [i_G(0)] in gear throughout
initial_wheel_speed_rad_s: 300.0  # [omega_w(0)] wheel speed at t = 0 (§8.2: 300 rad/s)

engine_torque_nm:                 # [T_e] 0 for t <= 20 s, 10 N m after
  points: [[0.0, 0.0], [20.0, 10.0]]
clutch_pedal:                     # [gamma] down (0) until 5 s, up (1) until 30 s, down after
  points: [[0.0, 0.0], [5.0, 1.0], [30.0, 0.0]]

duration_s: 50.0                  # simulated time [s]
step_s: 0.01                      # step h [s]: smooth linear ODEs, events located to 1 ns
output_decimation: 1              # record every step
