# ms-dxl-base parameters of the diffdrive base (seed 001 robot): TurtleBot3-size wheels on
# two X-series servos; limits as the simulator's diffdrive model.
model: diffdrive
port: /dev/ttyUSB0
baud: 57600
ids: [1, 2]
names: [left, right]
directions: [1, -1]                   # mirrored mounting: the right servo turns the other way
period_s: 0.02
servo_models: [1000, 1010, 1020, 1030, 1040, 1050, 1060, 1070, 1080, 1090, 1100, 1110, 1120, 1130, 1140, 1150, 1160, 1170, 1180, 1190, 1200, 1210, 1220, 1230, 1240, 1270, 1280]  # the X series (control_table.cpp)
geometry:
  wheel_radius: 0.033
  track: 0.16
  v_max: 0.5
  omega_max: 3.0
