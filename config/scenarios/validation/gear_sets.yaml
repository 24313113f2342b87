# Report §8.4, first full-vehicle test (fig 32): full throttle from rest up through the gears to
# terminal speed in top gear, then 25 % throttle and down through the gears to first; once for each
# gear set of Table 2. Schema: eco_sim.validation.schemas.GearSetTest; `drive` is an ordinary
# scenario (eco_sim.config.scenario.Scenario). SI units, in the key names; [report symbol].
name: "§8.4 full vehicle: gear sets"
description: >
  Longer gears give a higher terminal speed but less acceleration; the 5 -> 4 downshift at terminal
  speed shows engine braking.

gear_sets:                                   # label -> gear set file (Table 2, exact values)
  short: ../../gearsets/short.yaml           # base x 1.2
  base: ../../gearsets/base.yaml
  long: ../../gearsets/long.yaml             # base / 1.2

drive:
  name: gear-set drive
  vehicle: ../../vehicles/eco_academy_table3.yaml   # Table 3 vehicle; its gear set is replaced
  road: ../../roads/flat.yaml                       # straight and level, 20 km
  initial:
    speed_m_s: 0.0             # [xdot(0)] from rest
    gear: 1                    # [i_G(0)] first gear, clutch open; the launch controller closes it
    engine_speed_rad_s: 200.0  # [omega_e(0)] ~1910 rev/min, as in the original code
  duration_s: 560.0            # simulated time [s]
  step_s: 0.01                 # step h [s]: see convergence.yaml for the error at this step
  output_decimation: 10        # record every 0.1 s
  inputs:
    throttle:                  # [alpha_in] full until 400 s (terminal speed), then 25 %
      points: [[0.0, 1.0], [400.0, 0.25]]
    gear:                      # [i_G] up 1..5 while accelerating, down 5..1 at 25 % throttle
      points: [[0.0, 1], [6.0, 2], [11.0, 3], [18.0, 4], [25.0, 5],
               [400.0, 4], [440.0, 3], [480.0, 2], [520.0, 1]]
