# Resolution study of the SDD with each body's mass set to that of its shape (numerics.body_mass:
# geometric), WHM, λ_μ = 100, implicit viscous predictor. Beside studies/resolution.yaml it separates the
# discretisation error of the flow from the error of the discrete body's weight, Σ ρ_s/ψ_i⁰, which
# departs from ρ_s A by +3.4, +1.6, +0.3, +1.0, +0.5, −0.5 and 0.0 % at D/Δx = 8, 10, 12, 14, 18, 24, 36.
base: ../configs/sdd.yaml
name: resolution_geometric
set:
  numerics.viscous: implicit
  numerics.body_mass: geometric
  output.particle_frames: false
vary:
  numerics.resolution: [8, 10, 12, 14, 18, 24, 36]
sample_time: 30
