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
