# Joystick profile: the report's single-pedal mode on a gamepad stick (one axis: brake | dead zone |
# throttle). Schema: eco_driver.joy_mapping.JoyProfile.
name: gamepad single pedal
single_pedal:
  index: 1                # left stick vertical: +1 pushed forward, -1 pulled back
  scale: 1.0              # forward = throttle, back = brake
  offset: 0.0
  dead_zone: 0.0          # the single-pedal dead zone below does the work
single_pedal_dead_zone: 0.15  # |lever| <= 0.15: neither pedal (coasting)
deadman_button: 4         # LB must be held for throttle
gear_up_button: 3         # Y
gear_down_button: 0       # A
neutral_button: 1         # B
max_gear: 5
initial_gear: 0
watchdog_timeout_s: 0.5   # sim seconds without a Joy message -> throttle 0, brake
watchdog_brake: 1.0
