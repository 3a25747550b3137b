# NOT a broken case: a valid elastic scene without `loading`, the start of a --set case
version: 1
geometry:
  rectangle: {min: [0, 0], max: [0.05, 0.10]}
particles:
  spacing: 0.005
material:
  E: 200000
  nu: 0.3
boundary:
  - name: left
    edge: left
    symmetry: true
  - name: bottom
    edge: bottom
    symmetry: true
  - name: top
    edge: top
    traction: [0.0, 100.0]
