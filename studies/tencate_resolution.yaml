# ten Cate E1 (configs/tencate_e1.yaml) at d/dx = 6, 8 and 10, to the bottom, compared with the measured
# speed and gap curves (isph report --reference ten_cate; docs/cases.md, ten Cate).
base: ../configs/tencate_e1.yaml
name: tencate_resolution
vary:
  numerics.resolution: [6, 8, 10]
reference: ten_cate
sample_time: 50
