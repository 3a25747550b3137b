# The paper's creep plate (case 4.1) with symmetry (roller) supports on the left and top edges,
# so that the stress is uniform (validation C1): the mean axial creep strain must follow the
# Blackburn closed form at 88.263 MPa. Units: m, MPa, h, C.
version: 1
title: 304SS plate, 650 C, 88.263 MPa, symmetry supports (uniform stress)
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
  temperature: 650              # C
  creep:
    law: ornl-304h              # ORNL Blackburn equations for type 304(H), physics.md 5.1
    alpha: 1.0                  # rate factor (the paper's uncertainty factor; 1 = best estimate)
    hardening: units            # the paper's Blackburn splitting: two Kelvin units + one Maxwell unit
boundary:
  - name: left                  # roller: u = 0 on x = 0
    edge: left
    symmetry: true
  - name: top                   # roller: v = 0 on y = 0.10
    edge: top
    symmetry: true
  - name: bottom                # 88.263 MPa pulling down on the bottom edge
    edge: bottom
    traction: [0.0, -88.263]
loading:
  - load: {factor: 1.0}         # the bottom traction applied at t = 0 (the elastic preload)
  - hold: {duration: 1000.0}    # creep at constant load (h)
time:
  integrator: exponential       # euler | exponential | implicit
  tolerance: 1.0e-4             # local error, relative to the largest elastic strain
  creep_ratio: 0.1              # max creep-strain increment per step / elastic strain
  first_step: 1.0e-3            # h
  max_step: 50.0                # h
output:
  dir: runs/creep_plate_650C_symmetric
  times: [1, 10, 100, 1000]     # h (the end of the schedule is always an output time)
  history: {region: body, axis: y}
