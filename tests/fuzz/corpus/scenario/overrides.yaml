#! simulation.duration=
#! variants=[]
#! estimator.Ts=1e308
#! params.safety.kb=0.8
# §4.4.2 — Scenario 2: perfect model under relative state estimation.
# Bounded uniform noise on the ranges (±0.5 m) and on the measured velocities (±0.05 m/s, ±0.05 rad/s);
# each robot runs its own EKF and its own filter. Corollary 1 against Proposition 2.
# Thesis numbers: Kp = 0.05, Ts = 0.25 s, Q = 0.0025 I6, V = 0.01 I4, P0 = 0.1 I3, box ±0.5 m/s,
# ±0.15 rad/s, starts near (0, 3) and (0, -3), goals swapped, QP active below 2 m of measured range.
# Chosen (docs/scenarios.md): headings 0 and pi (the robots face each other, psi12 = pi as in
# Example 1, with the tag lines across the approach line); start perturbation 0.1 m in x for robot 1
# plus a seeded ±0.05 m jitter per run; initial estimate drawn from N(x0, P0); horizon 150 s
# (the 0.05 gain has a 20 s time constant); goal reached within 0.25 m.
name: s442-cor1-vs-prop2
description: "§4.4.2: Corollary 1 vs Proposition 2 under bounded range and velocity noise"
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
