# A quick resolution study: D/Δx = 6, 8, 10, 12 to t = 10, implicit viscous predictor.
base: ../configs/sdd.yaml
name: resolution_quick
set:
  numerics.viscous: implicit
  time.end: 10
  output.particle_frames: false
vary:
  numerics.resolution: [6, 8, 10, 12]
sample_time: 10
