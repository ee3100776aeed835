# An ellipse of aspect ratio r = 2 (major axis A = 1) held with its centre on the centreline of plane Couette
# flow and free to turn: a Jeffery orbit. Based on configs/sdr.yaml: channel 4 A wide between walls moving at
# ∓1 (γ̇ = 0.5), periodic along the flow over 8 A, the fluid starting from the linear profile. Re = U A/ν = 1
# with U the wall speed, so γ̇ A²/ν = 0.5. Walk-through: docs/own_case.md.
case: ellipse_shear  # a free label, optional: it selects nothing (docs/own_case.md)
title: Ellipse r = 2 held on the centreline of plane Couette flow, free to turn
physics:
  reynolds: 1
  density_ratio: 1.0
  gravity: [0.0, 0.0]
  wall_velocity_bottom: -1.0
  wall_velocity_top: 1.0
domain:
  width: 8.0
  height: 4.0
  periodic_x: true
bodies:
  - name: ellipse
    shape: ellipse
    diameter: 1.0      # the major axis A: the reference length, so numerics.resolution is A/Δx
    aspect_ratio: 2.0  # minor axis 0.5: 4 particles across it at resolution 8, the least allowed
    center: [4.0, 2.0]
    angle: 0.0         # major axis along the flow
    motion: rotating   # the centre is held; the body turns under the fluid's torque
initial_flow:
  kind: linear_shear   # the walls' Couette profile (the default is rest)
numerics:
  scheme: WHM
  viscosity_ratio: 100
  resolution: 8
  pressure_projection: incremental
  viscous: implicit
time:
  end: 20.0
  interval: 0.1
  frame_interval: 2.0
