# Engine of the realistic hatchback preset (../vehicles/hatchback.yaml): a 1.6 L naturally
# aspirated petrol four, 84 kW at 5565 rev/min, with overrun fuel cut-off, idle speed control,
# stall and optional stop-start (its accessory load is the vehicle file's `accessory:` section). Schema: eco_sim.models.parameters.EngineParams.
# Sources are named as in models/hatchback_1l6.yaml ([PHEM], [Hey], [Guz], [cal]); others below.

# Brake-torque and fuel map generated from models/hatchback_1l6.yaml (eco-sim engine-map ...).
map_file: hatchback_1l6_petrol.json
# The map's torque is brake (net) torque: friction and pumping are inside it (the closed-throttle
# row is [PHEM]'s motoring curve), so the drivetrain's b_e must be 0 (friction counted once).
map_torque: brake

# I_e [kg m^2]: crankshaft, flywheel and clutch of a 1.6 L four: 0.1-0.25 kg m^2 is usual for
# passenger-car petrol engines with a dual-mass or solid flywheel [Guz §2.4]; 0.15.
inertia_kg_m2: 0.15
# b_e [N m s/rad]: zero, friction is in the brake map (see map_torque).
viscous_friction_nm_s_rad: 0.0
# rho_f [kg/L]: petrol density, as the report's engine (EN 228: 0.720-0.775 kg/L).
fuel_density_kg_l: 0.7489
# omega_e(0) [rad/s]: the run starts with the engine idling (798 rev/min, [PHEM] idling speed).
initial_speed_rad_s: 83.57

# Overrun fuel cut-off ("deceleration fuel cut-off", standard on fuel-injected engines): fuel off
# with the pedal released in gear above 1500 rev/min; fuelling resumes below 1200 rev/min, before
# the idle controller needs it (typical calibrations cut above 1400-1800 and resume at 1000-1300
# rev/min) [cal].
fuel_cutoff: true
fuel_cutoff_speed_rad_s: 157.08          # omega_cut: 1500 rev/min
fuel_cutoff_resume_speed_rad_s: 125.66   # omega_resume: 1200 rev/min

# Idle speed control: holds [PHEM]'s idling speed of 798 rev/min.
idle_control: true
idle_speed_rad_s: 83.57                  # omega_idle: 798 rev/min [PHEM]
idle_control_gain: 2.0                   # k_idle: throttle per relative speed error [cal]
idle_control_max_throttle: 0.5           # alpha_idle,max: the idle air path's largest opening [cal]
stall_speed_rad_s: 41.89                 # omega_stall: 400 rev/min, half the idle speed [cal]
starter_torque_nm: 60.0                  # T_start: a 1.0-1.4 kW starter through a ~10:1 ring gear
start_speed_rad_s: 62.83                 # omega_start: 600 rev/min, the engine runs by itself
crank_time_max_s: 2.0                    # t_crank,max

# Stop-start: off by default (an option on this class of car; the lessons switch it on).
stop_start: false
# m_restart [g]: fuel of one restart. "Idling for more than 10 seconds uses more fuel than
# restarting" (Natural Resources Canada, fuel-efficient driving techniques): at most 10 s of idle
# fuel (about 1.5 g); measured restarts of warm engines cost 0.5-1.5 g (ANL, 2013 idle study) [cal].
restart_fuel_g: 1.0

# Gear-shift indicator: recommends gears that keep the engine within 1200..4000 rev/min.
shift_min_speed_rad_s: 125.66    # omega_shift,min: 1200 rev/min
shift_max_speed_rad_s: 418.88    # omega_shift,max: 4000 rev/min
