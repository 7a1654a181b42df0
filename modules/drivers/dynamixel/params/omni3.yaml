# ms-dxl-base / ms-dxl-emulator parameters of the omni3 base (seed 000 robot) on X-series
# servos. Geometry as the simulator's omni3 model (sim/README.md); the servos' Velocity Limit
# (read at start-up) lowers wheel_speed_max: an XM430-W210 (230 x 0.229 rpm = 5.5 rad/s)
# on 0.05 m wheels gives about 0.3 m/s.
model: omni3
port: /dev/ttyUSB0
baud: 57600
ids: [1, 2, 3]                        # wheels at 60, 180, 300 degrees from the body x axis
names: [left_front, back, right_front]
directions: [1, 1, 1]                 # -1 for a servo whose positive turn drives the wheel backwards
period_s: 0.02
servo_models: [1000, 1010, 1020, 1030, 1040, 1050, 1060, 1070, 1080, 1090, 1100, 1110, 1120, 1130, 1140, 1150, 1160, 1170, 1180, 1190, 1200, 1210, 1220, 1230, 1240, 1270, 1280]  # the X series (control_table.cpp)
profile_acceleration: 0               # 0 = the motor's own response
reply_margin_ms: 10
bus_lost_after: 10
watchdog_periods: 3
geometry:
  wheel_radius: 0.05
  wheel_base: 0.2
  wheel_angles_deg: [60, 180, 300]
  v_max: 2.0
  omega_max: 6.0
