# CFL-factor study in implicit mode, where the time step is set by advection alone and matters again.
base: ../configs/sdd.yaml
name: cfl_implicit
set:
  numerics.resolution: 10
  numerics.viscous: implicit
  output.particle_frames: false
vary:
  numerics.cfl: [0.0625, 0.125, 0.25, 0.5]
sample_time: 30
