# A quick CFL-factor study with the paper's explicit predictor: D/Δx = 8, WHM, λ_μ = 100, the disc's
# acceleration from rest to t = 2, where the time step's own error is largest. Minutes on one core.
base: ../configs/sdd.yaml
name: cfl_quick
set:
  numerics.resolution: 8
  time.end: 2
  output.particle_frames: false
vary:
  numerics.cfl: [0.5, 0.25, 0.125, 0.0625]
sample_time: 2
