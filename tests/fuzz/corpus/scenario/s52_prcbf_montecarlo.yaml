# §5.2 — PrCBF (5.17) with eta = 0.5, 100-run Monte Carlo, Gaussian noise everywhere:
# ranges N(0, 0.5), velocities N(0, 0.05 I3), and N(0, 1) on the position feedback of the nominal
# controller (variances; sigma = sqrt). E|e| and E|e|^2 come from each robot's EKF covariance:
# E|e|^2 ~ tr P_pp, E|e| <= sqrt(tr P_pp).
name: s52-prcbf-montecarlo
description: "§5.2: PrCBF (Thm 6, eta = 0.5), 100-run Monte Carlo under Gaussian noise"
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
  - {start: [0.1, 3.0, 0.0], goal: [0.0, -3.0, 0.0]}
  - {start: [0.0, -3.0, 3.141592653589793], goal: [0.0, 3.0, 3.141592653589793]}
start_jitter: 0.05
controller: {kind: proportional, Kp: 0.05}
estimator: {Ts: 0.25, Q: 0.0025, V: 0.01, P0: 0.1, init: {kind: sampled}}
noise:
  velocity: {kind: gaussian, linear: 0.2236, angular: 0.2236}
  position_feedback: {kind: gaussian, sigma: 1.0}
filter: {family: thm6, activation_range: 2.0}
simulation: {duration: 150, runs: 100, seed: 52, goal_tolerance: 0.5}
