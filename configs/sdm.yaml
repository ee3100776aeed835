# Single disc migration in plane Couette flow, the set-up of Feng, Hu & Joseph, J. Fluid Mech. 277 (1994)
# 271: a neutrally buoyant disc released at rest a quarter of the channel width from the bottom wall
# (centre 1 D from it) in a channel W = 4 D wide, walls moving at ∓ΔU/2, periodic along the flow over 2 W,
# the fluid started from the linear profile. With L = D and U = ΔU: walls at ∓0.5, Re = ΔU D/ν = 10, i.e.
# Re = ΔU W/ν = 40 and γ̇D²/ν = 2.5; the time unit is D/ΔU, so t = 800 is FHJ's 200 W/ΔU.
# Expected: the disc migrates to the centreline (y = 2), reaching it within 2 % of W by t_W ≈ 80 (t = 320).
case: sdm
title: Single disc migration in plane Couette flow (Feng, Hu & Joseph 1994), Re_W = 40
physics:
  reynolds: 10
  density_ratio: 1.0
  gravity: [0.0, 0.0]
  wall_velocity_bottom: -0.5
  wall_velocity_top: 0.5
domain:
  width: 8.0
  height: 4.0
  periodic_x: true
bodies:
  - name: disc
    diameter: 1.0
    center: [4.0, 1.0]
initial_flow:
  kind: linear_shear  # the walls' Couette profile
numerics:
  scheme: WHM
  viscosity_ratio: 100
  resolution: 8
  viscous: implicit
time:
  end: 800.0
  interval: 1.0
  frame_interval: 100.0
