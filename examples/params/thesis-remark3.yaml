# The §4.4 parameter set with Remark 3's decaying ISS bound: Mdot = -(alpha + 1) M, so that
#   M(t) = 0.1 exp(-1.5 t)  (M(0) = 0.1 m, lambda = alpha + 1 = 1.5 1/s, Mdot(0) = -0.15 m/s).
# Everything else is thesis-4.4.yaml. Mdot < -alpha M here, so Theorem 5's printed condition (4.12) does
# not give dH/dt >= -2 alpha H (claim thm5.decrease is falsified); the condition the proof needs
# (family thm5_decay) does. The certificate reports when the inclusion (4.11) first fails along M(t):
# M(t) < 4R/(2 gamma_h - 1) = 2/31, at t = ln(3.1/2)/1.5 = 0.292 s (docs/theory.md).
name: thesis-remark3
description: Simulation parameters of thesis §4.4 with Remark 3's decaying ISS bound M(t) = 0.1 exp(-1.5 t)
safety:
  R: 0.5
  alpha: 0.5
  w: [0.5, 0.5]
  gamma: [0.3, 0.3]
  kb: 0.7072
  eta: 0.5
  iss: {M: 0.1, Mdot: -0.15}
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
