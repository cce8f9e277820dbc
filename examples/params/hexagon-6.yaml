# Two ground robots with six UWB antennas each on a regular hexagon 0.32 m across (radius 0.16 m), the
# layout of the recordings that docs/bring-your-own-data.md describes. Collision disc 2R = 0.5 m. The
# turn rates reach 80 deg/s (1.4 rad/s): omega is the interval of the yaw rates these robots can use.
name: hexagon-6
description: Six antennas per robot on a 0.32 m hexagon, collision disc 0.5 m (docs/bring-your-own-data.md)
safety:
  R: 0.25
  alpha: 0.5
  w: [0.5, 0.5]
  gamma: [0.2, 0.2]
  kb: 0.7072
  eta: 0.5
  moments: {m1: 0.1, m2: 0.015}
inputs:
  v_box: [[-0.5, 0.5], [-0.5, 0.5]]
  omega: [-1.5, 1.5]
domain:
  rho_max: 8.0
sensors:
  tags1: [[0.16, 0.0], [0.08, 0.138564], [-0.08, 0.138564], [-0.16, 0.0], [-0.08, -0.138564], [0.08, -0.138564]]
  tags2: [[0.16, 0.0], [0.08, 0.138564], [-0.08, 0.138564], [-0.16, 0.0], [-0.08, -0.138564], [0.08, -0.138564]]
  range_noise: {kind: gaussian, sigma: 0.1}
