# ms-posture on the omni_team_10 field (sim/scenarios/omni_team_10.yaml `field:`): goals and
# references are validated against it. Every other parameter keeps its default.
field: {x_min: -8.0, x_max: 8.0, y_min: -6.0, y_max: 6.0}
