# Two equal discs released on either side of the centreline of plane Couette flow, 0.5 D apart across the flow and
# 2 D apart along it, free: the flow carries them towards each other, and they either pass or swap streamlines.
# Based on configs/sdr.yaml: channel 4 D wide between walls moving at ∓1 (γ̇ = 0.5), periodic along the flow over
# 16 D, the fluid starting from the linear profile, Re = 10. No contact model: only the no-overlap constraint
# (on by default) keeps the surfaces apart. Walk-through: docs/own_case.md, section 7.
case: discs_passing_shear
title: Two discs passing in plane Couette flow, 0.5 D apart across the flow
physics:
  reynolds: 10
  density_ratio: 1.0
  gravity: [0.0, 0.0]
  wall_velocity_bottom: -1.0
  wall_velocity_top: 1.0
domain:
  width: 16.0
  height: 4.0
  periodic_x: true
bodies:
  - name: upper
    diameter: 1.0
    center: [4.0, 2.25]
  - name: lower
    diameter: 1.0
    center: [6.0, 1.75]
initial_flow:
  kind: linear_shear
numerics:
  scheme: WHM
  viscosity_ratio: 100
  resolution: 8
  pressure_projection: incremental
  viscous: implicit
time:
  end: 24.0
  interval: 0.1
  frame_interval: 2.0
