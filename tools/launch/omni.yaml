name: omni
description: omni3 stack (seed 000). Ball estimation + interception entries and the arbiter;
  posture, range_fusion and the other omni modules are added by their owners.
vars: {robot: omni1}
processes:
  - name: arbiter
    command: ms-arbiter
    args: [--robot, "${robot}"]
    group: control
    restart: {policy: on-failure, max_retries: 3, backoff_s: 0.5}
  - name: ball_estimator
    command: ms-ball-estimator
    args: [--robot, "${robot}"]
    group: perception
    restart: {policy: on-failure, max_retries: 3, backoff_s: 0.5}
  - name: intercept
    command: ms-intercept
    args: [--robot, "${robot}"]
    group: control
    restart: {policy: on-failure, max_retries: 3, backoff_s: 0.5}
