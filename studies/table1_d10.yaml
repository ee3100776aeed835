# Table 1 with the paper's explicit viscous predictor at D/Δx = 10 (about 6×10⁴ steps for λ_μ = 100,
# ten times more for λ_μ = 1000).
base: ../configs/sdd.yaml
name: table1_d10
set:
  numerics.resolution: 10
  output.particle_frames: false
vary:
  numerics.scheme: [WHM]
  numerics.viscosity_ratio: [1, 3, 10, 30, 100, 300, 1000]
cases:
  - {numerics.scheme: WAM, numerics.viscosity_ratio: 100}
sample_time: 30
reference: table1
