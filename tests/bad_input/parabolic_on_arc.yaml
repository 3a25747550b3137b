# a parabolic traction on an arc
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
    edge: {arc: {center: [0, 0], radius: 0.05, from: 0, to: 90}}
    traction: {parabolic: {resultant: [0.0, -0.1]}}
