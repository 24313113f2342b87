# Base gear set of the report's §8.4 gear-set test (Table 2 "Base", which rounds these values;
# exact values from the original code). Schema: eco_sim.models.parameters.GearboxParams.
# G [-]: overall speed ratio omega_t/omega_w (engine speed / wheel speed, gearbox and final drive
# together) of gears 1..5; gear index 0 is neutral and has no ratio.
gear_ratios: [12.0, 8.0, 5.33, 3.555, 2.37]
# i_G(0) [-]: gear index at the start of a run, 0 = neutral; a scenario's `initial.gear` replaces it.
initial_gear: 0
