# Long gear set of the report's §8.4 gear-set test (Table 2 "Long"): the base set / 1.2, so less
# wheel torque and a higher top speed. Schema: eco_sim.models.parameters.GearboxParams.
# G [-]: overall speed ratio omega_t/omega_w of gears 1..5 (12, 8, 5.33, 3.555, 2.37 each / 1.2,
# written to full double precision).
gear_ratios: [10.0, 6.666666666666667, 4.441666666666667, 2.9625, 1.975]
# i_G(0) [-]: gear index at the start of a run, 0 = neutral; a scenario's `initial.gear` replaces it.
initial_gear: 0
