# Cantilever with a parabolic end shear (validation E3), Timoshenko & Goodier's closed form.
# L = 0.8 m, D = 0.1 m (L/D = 8), plane stress, P = 0.1 MN per metre of thickness, downwards.
# The clamp is ghost layers at x < 0 with U = 0 (the closed form's clamp differs slightly:
# docs/verification.md reports both). Units: m, MPa, MN.
version: 1
title: cantilever L/D = 8, parabolic end shear 0.1 MN
geometry:
  rectangle: {min: [0, -0.05], max: [0.8, 0.05]}   # 0 <= x <= L, -D/2 <= y <= D/2 (m)
particles:
  spacing: 0.005                # D/20 (m)
  lattice: square
kernel:
  radius: 2.1                   # r_e / l0
  scheme: consistent
material:
  plane: stress
  E: 200000                     # MPa
  nu: 0.3
  thickness: 1.0                # m
boundary:
  - name: clamp                 # x = 0: ghost layers with U = 0
    edge: left
    clamp: true
  - name: tip                   # x = L: parabolic shear, resultant 0.1 MN in -y
    edge: right
    traction: {parabolic: {resultant: [0.0, -0.1]}}
output:
  dir: runs/cantilever
