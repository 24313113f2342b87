# The Table 3 vehicle with the long gear set of Table 2 (base / 1.2), for the §8.4 gear-set test.
# Everything else as in eco_academy_table3.yaml.
extends: eco_academy_table3.yaml
# [G] overall ratios of gears 1..5, Table 2 "Long".
gearbox: ../gearsets/long.yaml
