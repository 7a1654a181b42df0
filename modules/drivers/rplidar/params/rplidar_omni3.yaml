# ms-rplidar on the omni3 robot: RPLIDAR A1/A2 at the body centre, front of the lidar
# along body x. The SCAN matches the simulator's omni3 scan (sim/README.md): 180 beams,
# ranges from the collider radius 0.25 m, max 8 m.
port: /dev/ttyUSB1
baud: 115200
max_age_s: 0.5        # a revolution older than this is not republished (the stack waits)
motor_pwm: 660        # A2/A3 accessory board motor speed (SET_MOTOR_PWM); an A1 uses DTR
scan:
  beams: 180
  origin_radius: 0.25
  max_range: 8.0
  min_range: 0.15
  mount: [0.0, 0.0, 0.0]   # x, y (m), yaw (deg) of the lidar in the body frame
  clockwise: true
  min_quality: 1
