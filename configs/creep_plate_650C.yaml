# The paper's creep plate (case 4.1): 304SS at 650 C, 10 cm high, 5 cm wide, fixed at the top,
# 88.263 MPa pulling on the bottom edge. Units: m, MPa, h, C.
version: 1
title: 304SS plate, 650 C, 88.263 MPa (paper case 4.1)
geometry:
  rectangle: {min: [0, 0], max: [0.05, 0.10]}   # width 0.05 m, height 0.10 m
particles:
  spacing: 0.001                # l0 (m): 50 x 100 particles
  lattice: square
kernel:
  radius: 2.1                   # r_e / l0
  scheme: consistent
material:
  plane: stress
  E: 144199                     # Blackburn's E(T) at 650 C (MPa), physics.md 5.1
  nu: 0.3
  thickness: 1.0                # m
boundary:
  - name: top                   # fixed at the top: ghost layers above y = 0.10 with U = 0
    edge: top
    clamp: true
  - name: bottom                # 88.263 MPa pulling down on the bottom edge
    edge: bottom
    traction: [0.0, -88.263]
output:
  dir: runs/creep_plate_650C
