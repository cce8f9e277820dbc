# Safety between samples (docs/theory.md): §4.4.2's Proposition 2 pair with a slow loop, T_s = 1.5 s,
# longer than 1/(2 alpha) = 1 s, the hold for which the thesis's conditions are proved safe between
# samples. `filter.sampled_data: true` replaces alpha by min(alpha, 1/(2 T_s)) = 1/3; the variant
# `prop2` runs the continuous-time gain for comparison. `relsafe certify` on this file decides the
# `.sampled` claims at T_s = 1.5 s with the sampled-data gain; summary.json reports the minimum
# distance between samples beside the sampled one.
name: s442-sampled-data
description: "Prop 2 with a 1.5 s loop: the sampled-data gain against the continuous-time one"
params: ../params/thesis-4.4.yaml
robots:
  - {start: [0.1, 3.0, 0.0], goal: [0.0, -3.0, 0.0]}
  - {start: [0.0, -3.0, 3.141592653589793], goal: [0.0, 3.0, 3.141592653589793]}
start_jitter: 0.05
controller: {kind: proportional, Kp: 0.05}
estimator:
  Ts: 1.5
  Q: 0.0025
  V: 0.01
  P0: 0.1
  beta: 0.0
  init: {kind: sampled}
noise:
  velocity: {kind: uniform, linear: 0.05, angular: 0.05}
filter: {family: prop2, activation_range: 2.0, sampled_data: true}
simulation: {duration: 150, runs: 20, seed: 442, goal_tolerance: 0.25}
variants:
  - {name: prop2_sampled_data, set: {filter.sampled_data: true}}
  - {name: prop2, set: {filter.sampled_data: false}}
