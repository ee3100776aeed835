# A disc settling in creeping flow on the axis of a closed 8 × 32 box (docs/cases.md, SDD in creeping flow): the
# SDD's disc and channel at Re = 0.1, released at the box's centre, so that its settling speed can be compared with
# the exact Stokes speed of the same box (report reference 'creeping_settling'; isphcli/creeping_flow.py).
# The particle Reynolds number is about 2e-4. About a minute on one core (1:08 beside other runs).
case: sdd
title: Disc settling in creeping flow (closed 8 x 32 box), WHM, viscosity ratio 100
physics:
  reynolds: 0.1
  density_ratio: 1.25
  gravity: [0.0, -1.0]
domain:
  width: 8.0
  height: 32.0
bodies:
  - name: disc
    shape: disc
    diameter: 1.0
    center: [4.0, 16.0]
numerics:
  scheme: WHM
  viscosity_ratio: 100
  resolution: 10
  viscous: implicit
  # a steady flow whose result does not move with the step (docs/method.md, Pressure projection)
  pressure_projection: incremental
  # the weight of the disc's shape, so that the comparison is of the drag alone (docs/method.md, Body mass)
  body_mass: geometric
time:
  end: 6.0
  interval: 0.1
output:
  particle_frames: false
