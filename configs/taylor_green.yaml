# Taylor–Green vortex decay in the periodic unit square (docs/cases.md, analytic cases), Re = 100.
case: taylor_green
title: Taylor-Green vortex, Re = 100
physics:
  reynolds: 100.0
domain:
  width: 1.0
  height: 1.0
  periodic_x: true
  periodic_y: true
initial_flow:
  kind: taylor_green
numerics:
  resolution: 50
time:
  end: 0.5
  interval: 0.01
  frame_interval: 0.1
