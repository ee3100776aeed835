# Single disc rotation in plane Couette flow: a neutrally buoyant disc (D = 1) held on the centreline of a
# channel 4 D wide between walls moving at ∓1 (shear rate γ̇ = 2/4 = 0.5), periodic along the flow over
# 8 D (twice the width, so that the disc's periodic images are as far from it as the walls); the fluid
# starts from the linear profile; the disc is free and stays on the centreline by symmetry. Re = U D/ν
# with U the wall speed, so the particle Reynolds number γ̇ D²/ν = Re/2. Steady ω/γ̇ → 1/2 in unbounded
# Stokes flow; confinement and inertia lower it.
case: sdr
title: Single disc rotation in plane Couette flow, W = 4 D, Re = 10 (γ̇ D²/ν = 5)
physics:
  reynolds: 10
  density_ratio: 1.0
  gravity: [0.0, 0.0]
  wall_velocity_bottom: -1.0
  wall_velocity_top: 1.0
domain:
  width: 8.0
  height: 4.0
  periodic_x: true
bodies:
  - name: disc
    diameter: 1.0
    center: [4.0, 2.0]
initial_flow:
  kind: linear_shear  # the walls' Couette profile
numerics:
  scheme: WHM
  viscosity_ratio: 100
  resolution: 8
  # the old pressure in the predictor: in this viscous-pressure flow the paper's total-pressure projection leaves
  # a steady rotation rate that moves with the time step (−ω/γ̇ = 0.498 / 0.476 at ξ = 0.125 / 0.03125 for D/W = 0.5,
  # Re_p = 0.1, against 0.420 in creeping flow; incremental: 0.431 / 0.430; docs/method.md, Pressure projection)
  pressure_projection: incremental
  viscous: implicit  # the incremental projection needs it (with the explicit predictor it goes unstable)
time:
  end: 5.0
  interval: 0.1
  frame_interval: 1.0
