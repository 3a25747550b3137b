# A 304SS plate with a central circular hole creeping at 650 C under a remote tension of
# 88.263 MPa (quarter model): the elastic peak of about 3 x 88 MPa at the hole edge relaxes
# as creep redistributes the stress. The default scheme of a body with a hole, `lifted`, and
# its default layer of boundary-conforming particles put particles on the hole's edge, so the
# peak is computed there: σ_yy at the hole within 0.26 % of an FE creep reference at every
# output time (docs/verification.md, "The lifted scheme"). About 8000 steps: 15-20 min on 2 cores.
# Units: m, MPa, h, C.
version: 1
title: 304SS plate with a hole, 650 C, remote 88.263 MPa (quarter model)
geometry:
  rectangle: {min: [0, 0], max: [0.04, 0.04]}   # quarter of a 80 mm x 80 mm plate
  holes:
    - circle: {center: [0, 0], radius: 0.01}    # hole radius a = 10 mm
particles:
  spacing: 0.0005               # l0 (m): a / l0 = 20
  lattice: square
  boundary_layers: 1            # particles on the hole's edge, with its normal (the default here)
kernel:
  scheme: lifted                # the default for a curved boundary (second order, stable under creep)
material:
  plane: stress
  E: 144199                     # Blackburn's E(T) at 650 C (MPa), physics.md 5.1
  nu: 0.3
  thickness: 1.0                # m
  temperature: 650              # C
  creep:
    law: ornl-304h
    hardening: units
boundary:
  - name: left                  # symmetry plane x = 0 (u = 0)
    edge: {segment: [[0, 0.01], [0, 0.04]]}
    symmetry: true
  - name: bottom                # symmetry plane y = 0 (v = 0)
    edge: {segment: [[0.01, 0], [0.04, 0]]}
    symmetry: true
  - name: right                 # remote tension along x
    edge: right
    traction: [88.263, 0.0]
loading:
  - load: {factor: 1.0}
  - hold: {duration: 1000.0}
time:
  integrator: exponential
  tolerance: 1.0e-4
  creep_ratio: 0.1
  first_step: 1.0e-3
  max_step: 50.0
output:
  dir: runs/plate_hole_creep_650C
  times: [1, 10, 100, 1000]
  history: {region: body, axis: x}
