# §4.4.1 — Scenario 1: perfect model and measurements, DEKF, Corollary 1, beta = 0 vs beta = 0.5.
# No noise anywhere (the DEKF is an ISS observer only without noise); the estimator starts at
# x_hat_0 = 0.9 x_0 (thesis). Other settings as in §4.4.2.
name: s441-dekf-beta
description: "§4.4.1: Corollary 1 with the DEKF (4.30), beta = 0 vs beta = 0.5, noiseless"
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
set:
  params.sensors.range_noise: {kind: none}
robots:
  - {start: [0.1, 3.0, 0.0], goal: [0.0, -3.0, 0.0]}
  - {start: [0.0, -3.0, 3.141592653589793], goal: [0.0, 3.0, 3.141592653589793]}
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
