# ms-arbiter --mode blend for the cart (seed 002 eqs. 14-15; thresholds of section 4).
# Keys proposed by the cart engineer; the arbiter owner defines the final names.
D_minus: 30.0        # px, mu_occ = 1 below
D_plus: 80.0         # px, mu_occ = 0 above
d_minus: 0.4         # m, mu_coll = 1 below
d_plus: 0.7          # m, mu_coll = 0 above
v_max: 0.6
omega_max: 1.5
pan_rate_max: 1.5
