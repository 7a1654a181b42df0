# Test stack for ms-scenario: one module answering the stand-in simulator, one helper
# that does not publish NODE_STATUS.
name: echo_stack
vars: {robot: robot1}
processes:
  - name: echo
    command: ms-test-echo
    args: [--robot, "${robot}"]
  - name: idle
    command: sleep
    args: ["600"]
    status: false
