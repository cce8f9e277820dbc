# A synthetic recording of two differential-drive robots with six UWB antennas each on a 0.32 m
# hexagon (docs/bring-your-own-data.md): 1 Hz rows of 1 s averages of 50 Hz ranges, turns up to
# 80 deg/s, a range bias of -0.26 m at 1 m and less falling to -0.09 m at 5 m and beyond, errors
# correlated across the antenna pairs (0.4), mocap truth and odometry derived from it.
#   relsafe synth-log examples/synthetic/two-robots-hexagon.yaml --out log.csv
params: ../params/hexagon-6.yaml
duration: 3600                    # s (an hour: enough nearly independent errors for a 95 % bound on the 0.99-quantile)
seed: 7
rows: {rate: 1.0, window: 1.0, sample_rate: 50}
motion:
  arena: 3.0                      # waypoints in [-3, 3]^2 m
  speed: [0.15, 0.45]             # m/s, drawn per waypoint
  max_turn_rate: 1.396            # rad/s (80 deg/s)
  keep_apart: 0.55                # m: a robot heading towards the other closer than 1.05 m (0.55 m in an encounter) turns away
  encounter: {period: 60, duration: 15, offset: 0.6}   # robot 2 drives alongside robot 1, 0.6 m to its left
bias:
  near: [1.0, -0.26]              # [distance m, bias m]: b(d) = -0.26 up to 1 m
  far: [5.0, -0.09]               # ... linear to -0.09 at 5 m, constant beyond
  pair_sigma: 0.02                # constant offset per antenna pair, N(0, 0.02^2)
error:
  sigma: 0.08                     # stationary std of the correlated error of a 1 s average (m)
  correlation: 0.4                # the share common to all pairs
  time_constant: 2.0              # s (Gauss-Markov)
  sample_sigma: 0.05              # white noise of one 50 Hz sample (m)
odometry: {linear: 0.02, angular: 0.02}   # std of the row twists derived from the truth (m/s, rad/s)
mocap: {position: 0.002, heading: 0.005}  # std of the truth (m, rad)
std_columns: true
