# ms-posture on the omni_team_10 field (sim/scenarios/omni_team_10.yaml `field:`): goals and
# references are validated against it. Every other parameter keeps its default.
field: {x_min: -8.0, x_max: 8.0, y_min: -6.0, y_max: 6.0}
# Every "mover" here is another robot that avoids too. The project's dynamics planner for
# movers (avoid_dynamics, modules/avoidance/README.md) predicts the other at constant
# velocity; with reciprocal avoidance that prediction is wrong and the head-on pair
# omni1/omni6 touch (min clearance -4 mm, 2 collisions, measured 15 Dec 2026 with
# `ms-scenario sim/scenarios/omni_team_10.yaml`). The team runs the seed's eq. 26 instead
# (min clearance 0.10 m). A reciprocal planner is open work (issue 14/15 notes).
avoid_dynamics: false
