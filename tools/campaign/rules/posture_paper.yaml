# Seed 000 rules for ms-posture (ms-campaign --rules paper): every documented departure of
# modules/posture/README.md and modules/avoidance/README.md switched off.
avoid_dynamics: false   # the seed: moving obstacles by eq. 26 at the robot's speed V_R
walls: false            # the seed's avoidance knows no walls
detour_lat_acc: 100.0   # the seed keeps the speed while detouring (cap sqrt(100 d_safe) > v_max)
avoid:
  side_hysteresis: 0.0  # the seed: eq. 25 alone picks the side every cycle
