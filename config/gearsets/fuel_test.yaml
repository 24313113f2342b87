# Six-speed gear set of the report's §8.4 fuel-efficiency test (Table 4).
# Schema: eco_sim.models.parameters.GearboxParams.
# G [-]: overall speed ratio omega_t/omega_w of gears 1..6.
gear_ratios: [12.0, 7.5, 5.0, 4.0, 3.0, 2.0]
# i_G(0) [-]: gear index at the start of a run, 0 = neutral; a scenario's `initial.gear` replaces it.
initial_gear: 0
