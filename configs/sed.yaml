# Single Ellipse Descent, the set-up of Xia, Connington, Rapaka, Yue, Feng & Chen, J. Fluid Mech. 625 (2009)
# 249: an ellipse of aspect ratio 2 (major axis A = 0.1 cm) and density 1.1 g/cm³ released from rest, its
# major axis at 45°, at the centre of a channel 4 A wide and 28 A high (walls), centre at (2 A, 24 A);
# ν = 0.01 cm²/s, g = 981 cm/s². With L = A and U = √(gA) = 9.9045 cm/s: Re = U A/ν = 99.045444 (exactly
# √98.1 × 10), gravity 1 along −y, the time unit √(A/g) = 0.010096 s. Expected (Xia et al.): the ellipse turns
# to fall broadside on (major axis horizontal), drifting sideways, at a terminal speed of about 1.3 cm/s
# (0.13 U), so it covers the 22 A to the bottom in about 170 time units.
case: sed
title: Single ellipse descent (Xia et al. 2009), aspect 2, density 1.1, 45° at release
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
  resolution: 18
  viscous: implicit
time:
  end: 170.0
  interval: 0.25
  frame_interval: 10.0
