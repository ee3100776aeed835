# Table 1 at the paper's resolution (D/Δx = 18), implicit, with the body-relative viscous form
# (numerics.viscous_form: body_relative; docs/method.md, The body-relative form) beside the stress form's
# studies/table1_implicit.yaml.
base: ../configs/sdd.yaml
name: table1_body_relative
set:
  numerics.viscous: implicit
  numerics.viscous_form: body_relative
  output.particle_frames: false
vary:
  numerics.scheme: [WHM]
  numerics.viscosity_ratio: [1, 3, 10, 30, 100, 300, 1000]
cases:
  - {numerics.scheme: WAM, numerics.viscosity_ratio: 100}
sample_time: 30
reference: table1
