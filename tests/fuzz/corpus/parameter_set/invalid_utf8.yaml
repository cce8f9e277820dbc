# Parameter set of the simulation studies of §4.4 (and §5.2 with the PrCBF keys).
# Numbers given by the thesis: R, alpha, w, the input box and omega bounds, the uniform range noise.
# Chosen where the thesis is silent (see docs/scenarios.md):
#   gamma = 0.3 m   : the error bound fed to Prop 1 / Prop 2; the thesis "determined the upper bound on
#                     estimation errors" by simulation without giving it. `relsafe simulate` reports the
#                     empirical bound (max |e|) of each campaign so it can be checked.
#   kb = 0.7072 m/s : just above the norm of the box corner sqrt(0.5^2 + 0.5^2) = 0.70711, so U_ad lies
#                     inside the kb ball (Assumption 1).
#   tags            : two tags per robot on the body x axis, 0.4 m apart (the robots are 0.4 m wide).
name: th�sis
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
