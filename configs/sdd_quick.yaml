# A quick Single Disc Descent: the paper's case (configs/sdd.yaml) at D/Δx = 8 with the implicit viscous
# predictor, to t = 10. Finishes in a few minutes on two cores.
case: sdd
title: Single disc descent, quick (D/dx = 8, implicit viscosity)
physics:
  reynolds: 39.15
  density_ratio: 1.25
  gravity: [0.0, -1.0]
domain:
  width: 8.0
  height: 24.0
bodies:
  - name: disc
    shape: disc
    diameter: 1.0
    center: [4.0, 16.0]
numerics:
  scheme: WHM
  viscosity_ratio: 100
  resolution: 8
  viscous: implicit
time:
  end: 10.0
  interval: 0.1
  frame_interval: 2.0
