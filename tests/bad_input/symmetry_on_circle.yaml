# a symmetry plane on a circular edge
version: 1
geometry:
  circle: {center: [0, 0], radius: 0.05}
particles:
  spacing: 0.005
material:
  E: 200000
  nu: 0.3
boundary:
  - name: rim
    edge: {circle: {center: [0, 0], radius: 0.05}}
    symmetry: true
