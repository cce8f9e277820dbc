# The passivity-based flocking controller (3.10)-(3.11) with Proposition 2 as the safety filter.
# Its synchronisation term k_sync [p_hat_12; sin psi_hat_12] pulls each robot toward the other, so
# without a filter they would meet; v_d is the proportional velocity toward a common goal region.
# Not a thesis simulation study: an example of the third nominal controller. Chosen: k_sync = 0.1,
# goals 1.6 m apart (above 2R + margin), the §4.4 noise.
name: flocking-prop2
description: "Flocking (3.10) toward neighbouring goals, filtered by Proposition 2"
params:
  name: thesis-4.4
  description: Simulation parameters of thesis §4.4 (bounded noise)
  safety:
    R: 0.5
    alpha: 0.5
    w: [0.5, 0.5]
    gamma: [0.3, 0.3]
    kb: 0.7072
    eta: 0.5
    iss: {M: 0.1, Mdot: 0.0}
    moments: {m1: 0.125, m2: 0.02}
  inputs:
    v_box: [[-0.5, 0.5], [-0.5, 0.5]]
    omega: [-0.15, 0.15]
  domain:
    rho_max: 8.0
  sensors:
    tags1: [[0.2, 0.0], [-0.2, 0.0]]
    tags2: [[0.2, 0.0], [-0.2, 0.0]]
    range_noise: {kind: uniform, half_width: 0.5}
robots:
  - {start: [-3.0, 2.0, 0.0], goal: [-0.8, 0.0, 0.0]}
  - {start: [3.0, -2.0, 0.0], goal: [0.8, 0.0, 0.0]}
controller: {kind: flocking, Kp: 0.05, k_sync: 0.1}
estimator: {Ts: 0.25, Q: 0.0025, V: 0.01, P0: 0.1, init: {kind: sampled}}
noise:
  velocity: {kind: uniform, linear: 0.05, angular: 0.05}
filter: {family: prop2, activation_range: 2.0}
simulation: {duration: 120, runs: 10, seed: 310, goal_tolerance: 0.5}
variants:
  - {name: none, set: {filter.family: none}}
  - {name: prop2, set: {filter.family: prop2}}
