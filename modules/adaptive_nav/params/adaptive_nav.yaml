# ms-adaptive-nav defaults (a navigate task's params v, r_min, eta, eta_avoid_scale override).
v: 0.5                # m/s (assumption A3)
r_min: 0.5            # m (assumption A2); the sim's robot params must use the same r_min
eta: 0.0              # <= 0: eta = v / r_min (DESIGN 6.2)
eta_avoid_scale: 2.0  # avoidance gain = 2 eta (see controller.h); 1 = the paper's single gain
default_period_s: 0.02
hold_wall_direction: true  # keep a wall-parallel theta_a through case (e); false = the paper
side_wall_tracking: true   # case (e): steer parallel to a face tracked over two ticks
body_radius: 0.0           # > 0: side hits inside the body's corridor turn it away (off)
