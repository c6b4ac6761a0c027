# The arm's own joystick (Kinova's three-axis joystick) mapped onto the Xbox
# 360 wired pad, as the study's baseline: one stick does everything, in one
# control mode at a time, and a button steps to the next mode:
#   translation: stick forward/back = x, left/right = y, twist = z;
#   wrist:       stick forward/back = pitch, left/right = roll, twist = yaw;
#   fingers:     stick forward = close, back = open (a step at a time while held).
# The left stick is the joystick; the right stick's left/right is its twist.
# Sticks read +1 at left/up (Linux xpad driver, as sensor_msgs/Joy).
#
# Each entry: axis or button (the Joy index), target, scale, offset and the
# mode it works in (none: every mode). Its value is scale * reading + offset;
# motion targets add their entries' values, a fraction of ~scale (m/s or
# rad/s); an action is pressed when its entry's value is at least 0.5.
# A mode change needs the sticks centred (else it is refused, and said).

modes: [translation, wrist, fingers]
trigger_axes: []  # no triggers used

mapping:
  # Translation mode
  - {axis: 1, target: linear_x, scale: 1.0, offset: 0.0, mode: translation}   # left stick up/down: forward = +x
  - {axis: 0, target: linear_y, scale: 1.0, offset: 0.0, mode: translation}   # left stick left/right: left = +y
  - {axis: 3, target: linear_z, scale: 1.0, offset: 0.0, mode: translation}   # right stick left/right (twist): left = up
  # Wrist mode
  - {axis: 1, target: angular_y, scale: 1.0, offset: 0.0, mode: wrist}        # left stick up/down: pitch
  - {axis: 0, target: angular_x, scale: -1.0, offset: 0.0, mode: wrist}       # left stick left/right: roll
  - {axis: 3, target: angular_z, scale: 1.0, offset: 0.0, mode: wrist}        # right stick left/right (twist): yaw
  # Fingers mode
  - {axis: 1, target: fingers_step_close, scale: 1.0, offset: 0.0, mode: fingers}   # left stick up: close a step while held
  - {axis: 1, target: fingers_step_open, scale: -1.0, offset: 0.0, mode: fingers}   # left stick down: open a step while held
  # Every mode
  - {button: 0, target: next_mode, scale: 1.0, offset: 0.0}   # A: the next mode (translation, wrist, fingers, ...)
  - {button: 8, target: home, scale: 1.0, offset: 0.0}        # Guide: home the arm, once per press
  - {button: 3, target: assist_toggle, scale: 1.0, offset: 0.0}  # Y: assistance on/off (xbox_teleop ~assist: blend; nothing otherwise)
