# The in-line geometry (docs/scenarios.md, "Which geometry"): headings -pi/2 and pi/2, so the robots face
# each other along the approach and all four tags lie on the approach line (the rank-deficient layout of
# docs/observability.md). Everything else as in the file it varies, s442_cor1_vs_prop2.yaml.
# §4.4.2 — Scenario 2: perfect model under relative state estimation.
# Bounded uniform noise on the ranges (±0.5 m) and on the measured velocities (±0.05 m/s, ±0.05 rad/s);
# each robot runs its own EKF and its own filter. Corollary 1 against Proposition 2.
# Thesis numbers: Kp = 0.05, Ts = 0.25 s, Q = 0.0025 I6, V = 0.01 I4, P0 = 0.1 I3, box ±0.5 m/s,
# ±0.15 rad/s, starts near (0, 3) and (0, -3), goals swapped, QP active below 2 m of measured range.
# Chosen (docs/scenarios.md): headings -pi/2 and pi/2 (the header above; psi12 = pi as in
# Example 1, the tag lines on the approach line); start perturbation 0.1 m in x for robot 1
# plus a seeded ±0.05 m jitter per run; initial estimate drawn from N(x0, P0); horizon 150 s
# (the 0.05 gain has a 20 s time constant); goal reached within 0.25 m.
name: s442-cor1-vs-prop2-inline
description: "§4.4.2: Corollary 1 vs Proposition 2 under bounded range and velocity noise, tags in line"
params: ../params/thesis-4.4.yaml
robots:
  - {start: [0.1, 3.0, -1.5707963267948966], goal: [0.0, -3.0, -1.5707963267948966]}
  - {start: [0.0, -3.0, 1.5707963267948966], goal: [0.0, 3.0, 1.5707963267948966]}
start_jitter: 0.05
controller: {kind: proportional, Kp: 0.05}
estimator:
  Ts: 0.25
  Q: 0.0025
  V: 0.01
  P0: 0.1
  beta: 0.0
  init: {kind: sampled}
noise:
  velocity: {kind: uniform, linear: 0.05, angular: 0.05}
filter: {family: cor1, activation_range: 2.0}
simulation: {duration: 150, runs: 20, seed: 442, goal_tolerance: 0.25}
variants:
  - {name: cor1, set: {filter.family: cor1}}
  - {name: prop2, set: {filter.family: prop2}}
