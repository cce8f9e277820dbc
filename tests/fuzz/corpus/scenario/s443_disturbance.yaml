# §4.4.3 — Scenario 3: §4.4.2 plus the additive velocity disturbance 0.3 sin(2 k Ts) m/s on the x and
# y axes of each robot's body frame (the robots face each other, so the disturbances do not cancel in
# the relative motion). The EKF does not model it. How it enters the bounds: not through a separate
# term — Prop 2's gamma covers the estimation error only, so this scenario tests whether the filters
# stay safe when Assumption 1 is stressed (docs/scenarios.md).
name: s443-disturbance
description: "§4.4.3: bounded noise plus 0.3 sin(2kTs) velocity disturbance"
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
  - {start: [0.1, 3.0, 0.0], goal: [0.0, -3.0, 0.0]}
  - {start: [0.0, -3.0, 3.141592653589793], goal: [0.0, 3.0, 3.141592653589793]}
start_jitter: 0.05
controller: {kind: proportional, Kp: 0.05}
estimator: {Ts: 0.25, Q: 0.0025, V: 0.01, P0: 0.1, init: {kind: sampled}}
noise:
  velocity: {kind: uniform, linear: 0.05, angular: 0.05}
disturbance: {amplitude: 0.3, frequency: 2.0}
filter: {family: cor1, activation_range: 2.0}
simulation: {duration: 150, runs: 20, seed: 443, goal_tolerance: 0.5}
variants:
  - {name: cor1, set: {filter.family: cor1}}
  - {name: prop2, set: {filter.family: prop2}}
  - {name: thm6, set: {filter.family: thm6}}
