# Test stack for ms-scenario's CPU accounting (issue 14's benchmark): the arbiter answers
# every lock-step tick; `burn` spends CPU in a shell loop (a known module-side cost, no
# NODE_STATUS) and then sleeps until the stop.
name: cpu_stack
vars: {robot: robot1}
processes:
  - name: arbiter
    command: ms-arbiter
    args: [--robot, "${robot}"]
  - name: burn
    command: sh
    args: [-c, "i=0; while [ $i -lt 100000 ]; do i=$((i+1)); done; exec sleep 600"]
    status: false
