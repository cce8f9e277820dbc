# §5.2 — PrCBF with a circular reference trajectory. The thesis gives no circle; chosen: both robots
# track the circle of radius 2 m about the origin at 0.1 rad/s (0.2 m/s), starting diametrically
# opposite and going round in opposite directions, so they meet head-on twice per lap (every ~31 s).
# Circle tracking uses feedforward plus a 0.1 proportional gain. Noise as in the §5.2 Monte Carlo.
name: s52-prcbf-circle
description: "§5.2: PrCBF (Thm 6, eta = 0.5) on a circular reference trajectory"
params:
  name: thesis-5.2
  description: PrCBF simulation parameters of thesis §5.2 (Gaussian noise, eta = 0.5)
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
    range_noise: {kind: gaussian, sigma: 0.7071}
robots:
  - {start: [2.0, 0.0, 0.0], goal: [2.0, 0.0, 0.0], circle_phase: 0.0, circle_direction: 1}
  - {start: [-2.0, 0.0, 3.141592653589793], goal: [-2.0, 0.0, 3.141592653589793], circle_phase: 3.141592653589793, circle_direction: -1}
controller:
  kind: circle
  Kp: [0.1, 0.1, 0.05]
  circle: {center: [0.0, 0.0], radius: 2.0, rate: 0.1}
estimator: {Ts: 0.25, Q: 0.0025, V: 0.01, P0: 0.1, init: {kind: sampled}}
noise:
  velocity: {kind: gaussian, linear: 0.2236, angular: 0.2236}
  position_feedback: {kind: gaussian, sigma: 1.0}
filter: {family: thm6, activation_range: 2.0}
simulation: {duration: 120, runs: 20, seed: 521, goal_tolerance: 1.0}
