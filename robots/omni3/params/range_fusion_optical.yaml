# ms-range-fusion --mode omni for the optical obstacle-sensing profile (ms-campaign
# --sensing optical: 60 beams, 3 cm range noise, 5 % dropouts; seed 000's robots detect
# obstacles optically). The defaults are made for the 360-beam / 3 mm scan.
range_sigma: 0.03       # m: the profile's range noise (break distance + 3 sigma, flatness tests)
flat_as_circles: true   # a row of touching cylinders looks straight at 6 deg / 3 cm: keep it
fit_rms_max: 0.04       # m: a noisy arc is still one circle
v_window: 25            # centres in the velocity fit (0.5 s): centre noise ~2-3 cm
v_fit_tol: 0.08         # m: manoeuvre test above the centre noise
