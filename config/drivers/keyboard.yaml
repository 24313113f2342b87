# Keyboard teleop profile. Schema: eco_driver.keyboard.KeyboardProfile. Pedal positions are
# fractions 0..1; rates are pedal travel per second.
throttle_rise_per_s: 0.5     # w held: throttle 0 -> 1 in 2 s
throttle_fall_per_s: 1.0     # w released: throttle back to 0 within 1 s (lifting off gently)
brake_rise_per_s: 1.0        # s held: brake 0 -> 1 in 1 s
brake_fall_per_s: 2.0        # s released: brake off within 0.5 s
max_throttle: 1.0            # throttle cap (lower it for beginners)
first_repeat_window_s: 0.7   # a key is held 0.7 s after its first press (terminal auto-repeat delay is 0.25-0.66 s)
repeat_window_s: 0.12        # and 0.12 s after each auto-repeat (repeat interval is 30-40 ms)
lever_step: 0.1              # single-pedal mode: lever travel per key press (lever -1..1)
single_pedal_dead_zone: 0.1  # single-pedal mode: |lever| <= 0.1 neither accelerates nor brakes
max_gear: 5                  # top gear of the base gear set
initial_gear: 0              # start in neutral
watchdog_timeout_s: 30.0     # sim seconds without any key -> throttle 0, brake (driver left the keyboard)
watchdog_brake: 1.0          # full brake when the watchdog trips
