# 2 L turbocharged gasoline engine of the Eco Academy report (§5.2), as used by its §8.4 tests.
# Schema: eco_sim.models.parameters.EngineParams. Units are SI and in the key names.
# The maps (torque and fuel flow over engine speed and throttle) are in the JSON file named below;
# see SOURCE.md in this folder for their provenance, axes and units.

# Engine torque T_e and fuel flow rate f_dot maps over (omega_e [rad/s], alpha [-]); JSON, kept as
# copied from the report's original code; path relative to this file.
map_file: 2L_Turbo_Gasoline.json

# I_e [kg m^2]: moment of inertia of crankshaft and flywheel (report Table 3: 1 kg m^2).
inertia_kg_m2: 1.0

# b_e [N m s/rad]: crankshaft coefficient of viscous friction, the only engine braking (Table 3: 0.4).
viscous_friction_nm_s_rad: 0.4

# rho_f [kg/L]: fuel density, real petrol, to report litres of fuel (L/100 km, mpg). The report
# scaled its density artificially (§8.4, eq 25); the original code used this real value.
fuel_density_kg_l: 0.7489

# omega_e(0) [rad/s]: engine speed at the start of a run (original code: 200 rad/s, ~1910 rev/min).
# A scenario's `initial.engine_speed_rad_s` replaces it.
initial_speed_rad_s: 200.0

# --- What the map's torque means, and the engine features (eco_sim.models.engine) -------------
# The report's engine has none of the features: every switch is off, so the report's §8 tests run
# on the bare map as the report describes it (§5.2). The values behind a switch that is off are
# not used; they are those of the realistic preset's engine, for a student who switches one on.

# The seed map's torque is taken as indicated torque: at throttle 0 it still gives +31.4 N m, and
# the drivetrain subtracts the friction b_e * omega_e of eq 3a (friction counted once, in b_e).
map_torque: indicated

# Overrun fuel cut-off: off (the report's map burns 0.3 g/s at throttle 0 at every speed).
fuel_cutoff: false
fuel_cutoff_speed_rad_s: 157.08          # omega_cut: 1500 rev/min
fuel_cutoff_resume_speed_rad_s: 125.66   # omega_resume: 1200 rev/min

# Idle speed control and stall: off (the report's engine idles where 31.4 N m = b_e omega_e).
idle_control: false
idle_speed_rad_s: 83.57                  # omega_idle: 798 rev/min
idle_control_gain: 2.0                   # k_idle: throttle per relative speed error
idle_control_max_throttle: 0.5           # alpha_idle,max
stall_speed_rad_s: 41.89                 # omega_stall: 400 rev/min
starter_torque_nm: 60.0                  # T_start
start_speed_rad_s: 62.83                 # omega_start: 600 rev/min
crank_time_max_s: 2.0                    # t_crank,max

# Stop-start: off.
stop_start: false
restart_fuel_g: 1.0                      # m_restart

# Gear-shift indicator: engine speeds it recommends a gear within (1200..4000 rev/min).
shift_min_speed_rad_s: 125.66    # omega_shift,min: 1200 rev/min
shift_max_speed_rad_s: 418.88    # omega_shift,max: 4000 rev/min
