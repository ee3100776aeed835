# A quick ten Cate run: experiment E1 (configs/tencate_e1.yaml) at d/dx = 4 to t = 10 (0.39 s, the sphere
# still accelerating): about 60 steps of 53,000 particles, a few minutes on one core.
case: tencate
title: ten Cate E1, quick (d/dx = 4, to t = 10)
physics:
  reynolds: 14.9635
  density_ratio: 1.154639
  gravity: [0.0, 0.0, -1.0]
domain:
  width: 6.666666666666667
  depth: 6.666666666666667
  height: 10.666666666666668
bodies:
  - name: sphere
    shape: sphere
    diameter: 1.0
    center: [3.3333333333333335, 3.3333333333333335, 8.5]
contact:
  no_overlap: false
numerics:
  scheme: WHM
  viscosity_ratio: 100
  resolution: 4
  viscous: implicit
  viscous_form: laplacian
  viscous_preconditioner: diagonal
  body_mass: geometric
time:
  end: 10
  interval: 0.5
output:
  particle_frames: false
