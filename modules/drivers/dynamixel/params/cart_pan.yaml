# ms-dxl-base parameters of the cart_pan base (seed 002 robot): two wheel servos and the
# pan servo (velocity mode, pan angle from its encoder since start-up: start with the
# camera facing forward). Limits as the simulator's cart_pan model.
model: cart_pan
port: /dev/ttyUSB0
baud: 57600
ids: [1, 2, 3]
names: [left, right, pan]
directions: [1, -1, 1]
period_s: 0.15
servo_models: [1000, 1010, 1020, 1030, 1040, 1050, 1060, 1070, 1080, 1090, 1100, 1110, 1120, 1130, 1140, 1150, 1160, 1170, 1180, 1190, 1200, 1210, 1220, 1230, 1240, 1270, 1280]  # the X series (control_table.cpp)
geometry:
  wheel_radius: 0.05
  track: 0.4
  v_max: 0.6
  omega_max: 1.5
  pan_rate_max: 1.5
  pan_min: -2.6
  pan_max: 2.6
  pan_ratio: 1.0
