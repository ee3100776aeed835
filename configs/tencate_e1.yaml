# ten Cate et al. (Phys. Fluids 14, 4012, 2002), experiment E1 (the paper's Re = 1.5): a sphere of
# d = 15 mm, rho_s = 1120 kg/m3, released at rest with its centre 127.5 mm above the bottom of a closed
# 100 x 100 x 160 mm box, in a fluid of rho_f = 970 kg/m3 and mu_f = 0.373 Pa s, g = 9.81 m/s2.
# Scaled with L = d and U = sqrt(g d) = 0.38360 m/s (docs/cases.md, ten Cate): Re = rho_f U d / mu_f,
# density ratio rho_s / rho_f, gravity 1 along -z, the time unit sqrt(d/g) = 0.039103 s; t = 128 is
# 5.01 s, past the measured gap curve's last point (4.12 s): the sphere lands on the bottom, where the
# lubrication force of the unresolved film and the no-overlap constraint (the default) stop it
# (docs/space3d.md, Near contact).
case: tencate
title: ten Cate E1, d/dx = 8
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
  model: lubrication
numerics:
  scheme: WHM
  viscosity_ratio: 100
  resolution: 8
  viscous: implicit
  viscous_form: laplacian
  viscous_preconditioner: diagonal
  body_mass: geometric
time:
  end: 128
  interval: 0.5
output:
  particle_frames: false
