# Single ellipse descent (configs/sed.yaml, Xia et al. 2009): a resolution series A/Δx = 12, 18, 24, 32
# (numerics.resolution is particles per reference length L = A, the major axis), released at 45°, and the
# same descent released at 5° (nearly broadside) at A/Δx = 18. Report: orientation, drift and terminal speed
# (`reference: sed`, isphcli/studies/comparisons/sed.py).
base: ../configs/sed.yaml
name: sed
set:
  output.particle_frames: false
vary:
  numerics.resolution: [12, 18, 24, 32]
cases:
  - {numerics.resolution: 18, bodies.0.angle: 5.0}
sample_time: 170
reference: sed
