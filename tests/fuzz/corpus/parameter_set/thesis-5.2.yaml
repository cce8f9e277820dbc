# Parameter set of the PrCBF simulation study of §5.2: the §4.4 set with Gaussian noise.
# The thesis writes the range noise as N(0, 0.5); we read the second argument as the variance (the
# same convention as its w ~ N(0_3, 0.05 I_3)), so sigma = sqrt(0.5) = 0.7071 m.
# Theorem 6 takes E|e| and E|e|^2 from the EKF covariance in simulation; `moments` here are the
# values used when no covariance is given (analysis of the parameter set alone).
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
