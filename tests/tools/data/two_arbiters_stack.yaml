# Test stack: two arbiters for one robot (what two stacks started on one LCM URL amount to).
# Both answer every lock-step tick; each hears the other's ACTUATIONs (issue 16.4).
name: two_arbiters
vars: {robot: robot1}
processes:
  - name: arbiter
    command: ms-arbiter
    args: [--robot, "${robot}"]
  - name: arbiter_twin
    command: ms-arbiter
    args: [--robot, "${robot}"]
