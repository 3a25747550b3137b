# a hole that covers the whole body: the geometry is empty
version: 1
geometry:
  rectangle: {min: [0, 0], max: [0.05, 0.10]}
  holes:
    - rectangle: {min: [-1, -1], max: [1, 1]}
particles:
  spacing: 0.005
material:
  E: 200000
  nu: 0.3
