# 3 boundary conditions + 30 particle groups = 33 group bits: more than the u32 bitmask holds
version: 1
geometry:
  rectangle: {min: [0, 0], max: [0.05, 0.10]}
particles:
  spacing: 0.005
  lattice: square
  groups:
    - {name: g00, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g01, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g02, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g03, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g04, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g05, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g06, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g07, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g08, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g09, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g10, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g11, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g12, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g13, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g14, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g15, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g16, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g17, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g18, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g19, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g20, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g21, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g22, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g23, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g24, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g25, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g26, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g27, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g28, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
    - {name: g29, region: {rectangle: {min: [0, 0], max: [0.05, 0.1]}}}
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
  linear: direct
output:
  times: [1, 10]
  history: {region: body, axis: y}
