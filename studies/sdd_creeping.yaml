# The settling speed of a disc in creeping flow against the exact Stokes speed of its box (docs/results.md, SDD in
# creeping flow): the resolution and the viscous term's two forms, and λ_μ = 1000 beside the default 100 at
# D/Δx = 18. 25 min of process time on one core (37 min of wall time beside other runs).
base: ../configs/sdd_creeping.yaml
name: sdd_creeping
vary:
  numerics.resolution: [10, 14, 18, 24]
  numerics.viscous_form: [stress, laplacian]
cases:
  - {numerics.resolution: 18, numerics.viscous_form: stress, numerics.viscosity_ratio: 1000}
  - {numerics.resolution: 18, numerics.viscous_form: laplacian, numerics.viscosity_ratio: 1000}
sample_time: 6.0
reference: creeping_settling
