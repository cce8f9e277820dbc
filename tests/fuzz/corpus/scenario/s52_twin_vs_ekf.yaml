# §5.2 PrCBF Monte Carlo (s52_prcbf_montecarlo.yaml, unchanged settings) with the plain EKF and the
# twin-aware estimator side by side, from a normal start and from a planted wrong-basin start.
# With two tags per robot every relative pose has a mirror twin with the same four ranges
# (docs/trust.md); `init: {kind: twin}` starts each robot's estimate at the mirror image of a draw
# from N(x0, P0): "the other robot is behind me" while it is 6 m ahead.
# estimator.kind twin_ekf: a bank of two EKFs (the pose and its twin) weighted by their innovations;
# the PrCBF is enforced for every hypothesis with weight >= 0.01 (one exact QP, several half-planes).
name: s52-twin-vs-ekf
description: "§5.2 PrCBF (eta = 0.5): plain EKF vs twin-aware estimator, normal and planted wrong-basin starts"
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
estimator: {kind: ekf, Ts: 0.25, Q: 0.0025, V: 0.01, P0: 0.1, init: {kind: sampled}}
noise:
  velocity: {kind: gaussian, linear: 0.2236, angular: 0.2236}
  position_feedback: {kind: gaussian, sigma: 1.0}
filter: {family: thm6, activation_range: 2.0}
simulation: {duration: 150, runs: 100, seed: 52, goal_tolerance: 0.5}
variants:
  - {name: ekf, set: {estimator.kind: ekf}}
  - {name: twin_ekf, set: {estimator.kind: twin_ekf}}
  - {name: ekf_planted, set: {estimator.kind: ekf, estimator.init.kind: twin}}
  - {name: twin_planted, set: {estimator.kind: twin_ekf, estimator.init.kind: twin}}
