# The report's gear-set study as a sweep: fuel of the Table 3 car, driven by the cycle follower over
# UDDS and HWFET, against the gear-set scale (every overall ratio G times the scale: 1.2 is the
# report's short set, 1/1.2 its long one) and the follower's up-shift speed.
# Run: eco-sim sweep config/sweeps/gearset_udds_hwfet.yaml  (CSV and figure in sweeps/<this stem>/).
# Schema: eco_sim.batch.sweep.SweepSpec. Paths are relative to this file.
name: Gear-set scale and up-shift speed on UDDS and HWFET
description: >
  5 gear-set scales x 3 up-shift speeds x 2 cycles = 30 variants of the Table 3 car on the flat
  road, at the default 5 ms step, each followed by the cycle follower (config/drivers).

scenario: ../scenarios/udds_drive.yaml   # vehicle, road, initial state, step (its duration: the cycle's)
cycles: [../cycles/udds.csv, ../cycles/hwfet.csv]
follower: ../drivers/cycle_follower.yaml

grid:
  gear_ratio_scale: [0.8333, 0.9, 1.0, 1.1, 1.2]   # [-] G_i times this (1/1.2 .. 1.2)
  follower.up_rpm: [2000.0, 2500.0, 3000.0]        # [rev/min] the follower's up-shift point
