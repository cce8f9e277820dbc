# The in-line geometry (docs/scenarios.md, "Which geometry"): headings -pi/2 and pi/2, so the robots face
# each other along the approach and all four tags lie on the approach line (the rank-deficient layout of
# docs/observability.md). Everything else as in the file it varies, s52_prcbf_montecarlo.yaml.
# §5.2 — PrCBF (5.17) with eta = 0.5, 100-run Monte Carlo, Gaussian noise everywhere:
# ranges N(0, 0.5), velocities N(0, 0.05 I3), and N(0, 1) on the position feedback of the nominal
# controller (variances; sigma = sqrt). E|e| and E|e|^2 come from each robot's EKF covariance:
# E|e|^2 ~ tr P_pp, E|e| <= sqrt(tr P_pp).
name: s52-prcbf-montecarlo-inline
description: "§5.2: PrCBF (Thm 6, eta = 0.5), 100-run Monte Carlo under Gaussian noise, tags in line"
params: ../params/thesis-5.2.yaml
robots:
  - {start: [0.1, 3.0, -1.5707963267948966], goal: [0.0, -3.0, -1.5707963267948966]}
  - {start: [0.0, -3.0, 1.5707963267948966], goal: [0.0, 3.0, 1.5707963267948966]}
start_jitter: 0.05
controller: {kind: proportional, Kp: 0.05}
estimator: {Ts: 0.25, Q: 0.0025, V: 0.01, P0: 0.1, init: {kind: sampled}}
noise:
  velocity: {kind: gaussian, linear: 0.2236, angular: 0.2236}
  position_feedback: {kind: gaussian, sigma: 1.0}
filter: {family: thm6, activation_range: 2.0}
simulation: {duration: 150, runs: 100, seed: 52, goal_tolerance: 0.5}
