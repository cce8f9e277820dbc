# §4.4.2 Proposition 2 (s442_cor1_vs_prop2.yaml, unchanged settings) with the plain EKF and the
# twin-aware estimator side by side, from a normal start and from a planted wrong-basin start
# (`init: {kind: twin}`: the estimate starts at the mirror twin of a draw from N(x0, P0), the pose
# with the same four ranges on the other side of the robot's tag line; docs/trust.md).
name: s442-twin-vs-ekf
description: "§4.4.2 Proposition 2: plain EKF vs twin-aware estimator, normal and planted wrong-basin starts"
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
estimator: {kind: ekf, Ts: 0.25, Q: 0.0025, V: 0.01, P0: 0.1, beta: 0.0, init: {kind: sampled}}
noise:
  velocity: {kind: uniform, linear: 0.05, angular: 0.05}
filter: {family: prop2, activation_range: 2.0}
simulation: {duration: 150, runs: 20, seed: 442, goal_tolerance: 0.25}
variants:
  - {name: ekf, set: {estimator.kind: ekf}}
  - {name: twin_ekf, set: {estimator.kind: twin_ekf}}
  - {name: ekf_planted, set: {estimator.kind: ekf, estimator.init.kind: twin}}
  - {name: twin_planted, set: {estimator.kind: twin_ekf, estimator.init.kind: twin}}
