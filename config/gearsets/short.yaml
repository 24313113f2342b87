# Short gear set of the report's §8.4 gear-set test (Table 2 "Short"): the base set x 1.2, so more
# wheel torque and a lower top speed. Schema: eco_sim.models.parameters.GearboxParams.
# G [-]: overall speed ratio omega_t/omega_w of gears 1..5 (12, 8, 5.33, 3.555, 2.37 each x 1.2).
gear_ratios: [14.4, 9.6, 6.396, 4.266, 2.844]
# i_G(0) [-]: gear index at the start of a run, 0 = neutral; a scenario's `initial.gear` replaces it.
initial_gear: 0
