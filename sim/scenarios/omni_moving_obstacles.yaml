# Seed 000 Section V.B: stabilize from (-3, 0) to (3, 0) across the paths of two moving
# robots (cylinders r = 0.25 m at 1 m/s) timed to meet the robot on its straight line:
# mover1 crosses x = -1 upwards at y = 0 at t ~ 1.5 s, mover2 crosses x = 1 downwards at
# t ~ 2.6 s. Avoidance through the relative velocity (eq. 26). Expect no collision.
name: omni_moving_obstacles
duration_s: 15
seed: 1
physics_hz: 1000
field: {x_min: -6, x_max: 6, y_min: -4, y_max: 4, walls: true}
robots:
  - name: omni1
    model: omni3
    pose: [-3.0, 0.0, 0.0]
    control_period_s: 0.02
    params: {v_max: 2.0, accel_max: 2.5}
    sensors:
      scan: {n: 360, max_range: 6.0, noise: 0.003}
    stack: tools/launch/omni.yaml
    task: {task: stabilize, goal: [3.0, 0.0, 0.0]}
obstacles:
  - {name: mover1, shape: cylinder, pose: [-1.0, -1.5], size: [0.25, 0.5],
     path: {type: line, points: [[-1.0, -1.5], [-1.0, 3.5]], speed: 1.0}}
  - {name: mover2, shape: cylinder, pose: [1.0, 2.6], size: [0.25, 0.5],
     path: {type: line, points: [[1.0, 2.6], [1.0, -3.5]], speed: 1.0}}
end: {type: at_goal, robot: omni1, tol_m: 0.02, settle_s: 0.5}
metrics: {safety_radius_m: 0.5}
expect:
  collisions: {max: 0}
  final_position_error_m: {max: 0.02}
  missed_deadlines: {max: 0}
