# The in-line geometry (docs/scenarios.md, "Which geometry"): headings -pi/2 and pi/2, so the robots face
# each other along the approach and all four tags lie on the approach line (the rank-deficient layout of
# docs/observability.md). Everything else as in the file it varies, s441_dekf_beta.yaml.
# §4.4.1 — Scenario 1: perfect model and measurements, DEKF, Corollary 1, beta = 0 vs beta = 0.5.
# No noise anywhere (the DEKF is an ISS observer only without noise); the estimator starts at
# x_hat_0 = 0.9 x_0 (thesis). Other settings as in §4.4.2.
name: s441-dekf-beta-inline
description: "§4.4.1: Corollary 1 with the DEKF (4.30), beta = 0 vs beta = 0.5, noiseless, tags in line"
params: ../params/thesis-4.4.yaml
set:
  params.sensors.range_noise: {kind: none}
robots:
  - {start: [0.1, 3.0, -1.5707963267948966], goal: [0.0, -3.0, -1.5707963267948966]}
  - {start: [0.0, -3.0, 1.5707963267948966], goal: [0.0, 3.0, 1.5707963267948966]}
controller: {kind: proportional, Kp: 0.05}
estimator:
  Ts: 0.25
  Q: 0.0025
  V: 0.01
  P0: 0.1
  init: {kind: scaled, scale: 0.9}
noise:
  velocity: {kind: none}
filter: {family: cor1, activation_range: 2.0}
simulation: {duration: 150, runs: 1, seed: 441, goal_tolerance: 0.25}
variants:
  - {name: beta0, set: {estimator.beta: 0.0}}
  - {name: beta0.5, set: {estimator.beta: 0.5}}
