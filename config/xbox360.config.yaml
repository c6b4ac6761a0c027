# Xbox 360 wired pad (Linux xpad driver), as sensor_msgs/Joy from the joy node:
# sticks read +1 at left/up, triggers +1 at rest and -1 fully pressed, the
# D-pad is two axes (+1 at left/up). The lab's 2016 layout.
#
# Each entry: axis or button (the Joy index), target, scale, offset. Its value
# is scale * reading + offset. Motion targets add their entries' values, a
# fraction of ~scale (m/s or rad/s); action targets are pressed when every one
# of their entries has a value of at least 0.5 (two entries = a chord).
# A, B, X (buttons 0-2) and the stick clicks (9, 10) are deliberately free;
# Y (3) toggles assistance when the teleop has ~assist: blend (docs/assist.md).

trigger_axes: [2, 5]  # LT, RT: rest at +1 but read 0 until first touched

mapping:
  # Arm motion (arm mode)
  - {axis: 1, target: linear_x, scale: 1.0, offset: 0.0}     # left stick up/down: up = +x
  - {axis: 0, target: linear_y, scale: 1.0, offset: 0.0}     # left stick left/right: left = +y
  - {axis: 2, target: linear_z, scale: -0.5, offset: 0.5}    # LT: 0 at rest .. 1 pressed = up
  - {axis: 5, target: linear_z, scale: 0.5, offset: -0.5}    # RT: 0 at rest .. -1 pressed = down
  - {axis: 4, target: angular_x, scale: 1.0, offset: 0.0}    # right stick up/down: roll
  - {axis: 3, target: angular_y, scale: 1.0, offset: 0.0}    # right stick left/right: pitch
  - {button: 4, target: angular_z, scale: -1.0, offset: 0.0} # LB: yaw -z
  - {button: 5, target: angular_z, scale: 1.0, offset: 0.0}  # RB: yaw +z
  # Fingers
  - {axis: 7, target: fingers_open, scale: 1.0, offset: 0.0}        # D-pad up: open fully
  - {axis: 7, target: fingers_close, scale: -1.0, offset: 0.0}      # D-pad down: close fully
  - {axis: 6, target: fingers_step_close, scale: 1.0, offset: 0.0}  # D-pad left: close a step while held
  - {axis: 6, target: fingers_step_open, scale: -1.0, offset: 0.0}  # D-pad right: open a step while held
  # Arm and mode
  - {button: 8, target: home, scale: 1.0, offset: 0.0}         # Guide: home the arm, once per press
  - {button: 3, target: assist_toggle, scale: 1.0, offset: 0.0}  # Y: assistance on/off (xbox_teleop ~assist: blend; nothing otherwise)
  - {button: 6, target: mode_switch, scale: 1.0, offset: 0.0}  # Back  } held together for ~mode_hold:
  - {button: 7, target: mode_switch, scale: 1.0, offset: 0.0}  # Start } toggle arm / base mode
  # Base motion (base mode, only while the deadman is held)
  - {button: 5, target: deadman, scale: 1.0, offset: 0.0}          # RB: deadman
  - {axis: 1, target: base_linear_x, scale: 1.0, offset: 0.0}      # left stick up/down: forward
  - {axis: 0, target: base_angular_z, scale: 1.0, offset: 0.0}     # left stick left/right: turn left
