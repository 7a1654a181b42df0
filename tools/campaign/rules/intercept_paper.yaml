# Seed 000 rules for ms-intercept (ms-campaign --rules paper): the issue-14 departures of
# modules/intercept/README.md switched off. (The braking-distance guard toward obstacles
# has no switch; it stays, without the lag allowance.)
walls: false       # the seed's interception knows no walls
guard_lag_s: 0.0   # no command-lag allowance in the guard
turn_accel_share: 0.0  # the seed's orientation law turns independently of the speed
