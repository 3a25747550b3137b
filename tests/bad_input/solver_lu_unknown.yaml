# unknown solver.lu
version: 1
geometry:
  rectangle: {min: [0, 0], max: [0.05, 0.10]}
particles:
  spacing: 0.005
  lattice: square
kernel:
  radius: 2.1
  scheme: consistent
material:
  plane: stress
  E: 144199
  nu: 0.3
  thickness: 1.0
  temperature: 650
  creep:
    law: ornl-304h
    alpha: 1.0
boundary:
  - name: left
    edge: left
    symmetry: true
  - name: top
    edge: top
    symmetry: true
  - name: bottom
    edge: bottom
    traction: [0.0, -88.263]
loading:
  - load: {factor: 1.0}
  - hold: {duration: 10.0}
time:
  max_step: 5.0
solver:
  linear: iterative
  lu: umfpac
output:
  times: [1, 10]
  history: {region: body, axis: y}
