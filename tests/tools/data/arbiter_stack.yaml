# Test stack for ms-scenario against the real simulator: the arbiter alone answers every
# lock-step tick (zeros, or the watchdog ramp when the selected controller is absent).
name: arbiter_only
vars: {robot: robot1}
processes:
  - name: arbiter
    command: ms-arbiter
    args: [--robot, "${robot}"]
