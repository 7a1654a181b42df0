# Seed 001 rules for ms-adaptive-nav (ms-campaign --rules paper): every departure of
# modules/adaptive_nav/README.md switched off.
v: 0.5                # m/s (assumption A3)
r_min: 0.5            # m (assumption A2); the sim's robot params must use the same r_min
eta: 0.0              # <= 0: eta = v / r_min (DESIGN 6.2)
eta_avoid_scale: 1.0  # the paper: a single gain eta
default_period_s: 0.02
hold_wall_direction: false  # the paper
side_wall_tracking: false   # the paper
corridor_half_width: 0.0   # the paper: a point robot
hit_memory_s: 0.0          # the paper: no memory
final_arc: false           # the paper: theta_d frozen at theta(t_f) (eqs. 31-35)
