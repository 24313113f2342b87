# Joystick profile: Logitech G29 steering wheel with pedals through the ROS `joy` node.
# Schema: eco_driver.joy_mapping.JoyProfile. The G29's pedal axes rest at +1 (pedal up) and read -1
# with the pedal floored; scale -0.5 and offset 0.5 turn that into a 0..1 pedal position.
name: logitech g29
throttle:
  index: 2                # accelerator pedal: +1 up .. -1 floored
  scale: -0.5             # pedal position = 0.5 - 0.5 * axis
  offset: 0.5
  dead_zone: 0.02         # 2 % of travel: the pedal's rest position noise
  wait_until_moved: true  # the joy node reports 0.0 (= half pressed) until a pedal first moves
brake:
  index: 3                # brake pedal: +1 up .. -1 floored
  scale: -0.5
  offset: 0.5
  dead_zone: 0.02
  wait_until_moved: true
deadman_button: null      # the driver's foot is the deadman: a released pedal reads 0
gear_up_button: 4         # right paddle: one gear up per pull
gear_down_button: 5       # left paddle: one gear down per pull (not below first)
neutral_button: 0         # cross (X) button on the wheel: neutral
max_gear: 5               # top gear of the base gear set
initial_gear: 0           # start in neutral
watchdog_timeout_s: 0.5   # sim seconds without a Joy message -> throttle 0, brake
watchdog_brake: 1.0       # full brake when the watchdog trips
