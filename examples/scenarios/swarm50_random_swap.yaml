# Fifty robots in a 20 m x 20 m square, each sent to another robot's start (one random cycle through
# all of them), under the noise of §4.4.2 (ranges ±0.5 m, measured velocities ±0.05 m/s, ±0.05 rad/s).
# Starts at least 1.5 m apart, drawn from the generator's own seed (the same swarm for every run; the
# run seed draws the noises and the initial estimates). One EKF per neighbour within the 4 m sensing
# range; one QP per robot with a half-plane per neighbour closer than the 2 m activation range.
# Corollary 1, Proposition 2 and Theorem 6 side by side (docs/swarm.md).
name: swarm50-random-swap
description: "50 robots in a random swap under the §4.4.2 noise: Cor 1, Prop 2, Thm 6"
params: ../params/thesis-4.4.yaml
swarm: {layout: random_swap, count: 50, region: [[-10, 10], [-10, 10]], spacing: 1.5, seed: 50}
sensing: {range: 4.0}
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
simulation: {duration: 300, runs: 4, seed: 50, goal_tolerance: 0.25}
variants:
  - {name: cor1, set: {filter.family: cor1}}
  - {name: prop2, set: {filter.family: prop2}}
  - {name: thm6, set: {filter.family: thm6}}
