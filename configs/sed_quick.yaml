# A quick Single Ellipse Descent: the case of configs/sed.yaml (Xia et al. 2009) at A/Δx = 8 with the
# implicit viscous predictor, to t = 170, near the bottom.
# Finishes in about three minutes on one core.
case: sed
title: Single ellipse descent, quick (A/dx = 8, implicit viscosity)
physics:
  reynolds: 99.045444
  density_ratio: 1.1
  gravity: [0.0, -1.0]
domain:
  width: 4.0
  height: 28.0
bodies:
  - name: ellipse
    shape: ellipse
    diameter: 1.0
    aspect_ratio: 2.0
    center: [2.0, 24.0]
    angle: 45.0
numerics:
  # each of the ellipse's N particles weighs ρ_s A/N: with the paper's m_i = ρ_s/ψ_i⁰ the body's weight, and
  # with the weight fixed ('geometric') still its distribution, follow how its particles sit on the fluid lattice
  # at release, which moved the terminal speed by 2.7 % and 0.8 % (docs/method.md, Body mass)
  body_mass: uniform
  scheme: WHM
  viscosity_ratio: 100
  resolution: 8
  viscous: implicit
time:
  end: 170.0
  interval: 0.25
  frame_interval: 10.0
