# Uniaxial tension patch (validation E2): a quarter model of a plate in tension.
# Exact solution: u = -nu*s*x/E, v = s*y/E (plane stress). Units: m, MPa.
version: 1                      # scene format version
title: tension patch, quarter plate, 100 MPa
geometry:
  rectangle: {min: [0, 0], max: [0.05, 0.10]}   # 0 <= x <= width, 0 <= y <= height (m)
particles:
  spacing: 0.001                # lattice spacing l0 (m)
  lattice: square               # square | hex
kernel:
  radius: 2.1                   # r_e / l0
  scheme: consistent            # paper | consistent | variational
material:
  plane: stress                 # stress | strain
  E: 200000                     # Young's modulus (MPa)
  nu: 0.3                       # Poisson's ratio
  thickness: 1.0                # m
boundary:
  - name: left                  # x = 0: symmetry (roller) plane
    edge: left
    symmetry: true
  - name: bottom                # y = 0: symmetry (roller) plane
    edge: bottom
    symmetry: true
  - name: top                   # y = height: 100 MPa tension
    edge: top
    traction: [0.0, 100.0]      # traction vector (MPa)
output:
  dir: runs/tension             # run directory
  fields: [U, R, D, strain, stress, von_mises]
