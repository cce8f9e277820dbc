# Example 1 of §4.1 and its follow-up after Proposition 2: R = 1/2, alpha(h) = 2h, w = 1/2,
# gamma = kb = 1. The thesis gives no input box; [-1, 1]^2 contains Example 1's input v = [1, 0].
# Note that this box is not inside the kb ball (its corners have norm sqrt(2) > kb = 1): the
# admissible inputs of Assumption 1 are the box intersected with the kb ball.
name: example-1
description: Thesis Example 1 (§4.1) and the Proposition 1/2 follow-up
safety:
  R: 0.5
  alpha: 2.0
  w: [0.5, 0.5]
  gamma: [1.0, 1.0]
  kb: 1.0
  eta: 0.5
  iss: {M: 0.1, Mdot: 0.0}
  moments: {m1: 0.125, m2: 0.02}
inputs:
  v_box: [[-1.0, 1.0], [-1.0, 1.0]]
  omega: [-0.15, 0.15]
domain:
  rho_max: 8.0
sensors:
  tags1: [[0.2, 0.0], [-0.2, 0.0]]
  tags2: [[0.2, 0.0], [-0.2, 0.0]]
  range_noise: {kind: uniform, half_width: 0.5}
