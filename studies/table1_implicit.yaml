# Table 1 at the paper's resolution (D/Δx = 18) with the implicit viscous predictor, which removes the
# viscous time-step limit (2×10⁵ explicit steps for λ_μ = 100, 2×10⁶ for λ_μ = 1000).
base: ../configs/sdd.yaml
name: table1_implicit
set:
  numerics.viscous: implicit
  output.particle_frames: false
vary:
  numerics.scheme: [WHM]
  numerics.viscosity_ratio: [1, 3, 10, 30, 100, 300, 1000]
cases:
  - {numerics.scheme: WAM, numerics.viscosity_ratio: 100}
sample_time: 30
reference: table1
