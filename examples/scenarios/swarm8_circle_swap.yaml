# Eight robots swapping places across a circle of radius 4 m (the classic swarm test), under the noise
# of §4.4.2: uniform range noise ±0.5 m (the parameter set), measured velocities ±0.05 m/s and
# ±0.05 rad/s. Every robot keeps one EKF per neighbour within the 6 m sensing range (created when the
# neighbour comes within range, from a draw of N(x0, P0)) and solves one QP with one half-plane per
# neighbour closer than the 2 m activation range. Corollary 1, Proposition 2 and Theorem 6 side by side.
# Chosen (docs/swarm.md): the thesis gains of §4.4 (Kp = 0.05, Ts = 0.25 s, Q, V, P0); a seeded
# ±0.05 m start jitter per run breaks the symmetry of the circle; horizon 240 s (8 m at a 20 s time
# constant, plus the crossing).
name: swarm8-circle-swap
description: "8 robots swap places across a 4 m circle under the §4.4.2 noise: Cor 1, Prop 2, Thm 6"
params: ../params/thesis-4.4.yaml
swarm: {layout: circle_swap, count: 8, radius: 4.0}
sensing: {range: 6.0}
start_jitter: 0.05
controller: {kind: proportional, Kp: 0.05}
estimator:
  Ts: 0.25
  Q: 0.0025
  V: 0.01
  P0: 0.1
  init: {kind: sampled}
noise:
  velocity: {kind: uniform, linear: 0.05, angular: 0.05}
filter: {family: cor1, activation_range: 2.0}
simulation: {duration: 240, runs: 10, seed: 8, goal_tolerance: 0.25}
variants:
  - {name: cor1, set: {filter.family: cor1}}
  - {name: prop2, set: {filter.family: prop2}}
  - {name: thm6, set: {filter.family: thm6}}
