# Joystick profile: an Xbox-style gamepad through the ROS `joy` node (sensor_msgs/Joy on /joy).
# Schema: eco_driver.joy_mapping.JoyProfile. Axis values from the joy node are -1..1; each pedal is
# clamp(scale * axis + offset, 0, 1) with a dead zone. Indices follow the joy node's Linux
# (evdev) numbering for an Xbox 360/One pad.
name: xbox gamepad
throttle:
  index: 5                # right trigger (RT): rests at +1, fully pulled -1
  scale: -0.5             # +1 -> 0, -1 -> 1: pedal position grows as the trigger is pulled
  offset: 0.5
  dead_zone: 0.05         # the first 5 % of travel reads as released (trigger noise at rest)
  wait_until_moved: true  # the joy node reports 0.0 (= half pulled) until the trigger first moves
brake:
  index: 2                # left trigger (LT), same travel as RT
  scale: -0.5
  offset: 0.5
  dead_zone: 0.05
  wait_until_moved: true
deadman_button: 4         # LB must be held for any throttle (teleop_twist_joy's enable button)
gear_up_button: 3         # Y: one gear up per press
gear_down_button: 0       # A: one gear down per press (not below first)
neutral_button: 1         # B: neutral
max_gear: 5               # top gear of the base gear set
initial_gear: 0           # start in neutral
watchdog_timeout_s: 0.5   # sim seconds without a Joy message -> throttle 0, brake (joy repeats at 20 Hz)
watchdog_brake: 1.0       # full brake when the watchdog trips
