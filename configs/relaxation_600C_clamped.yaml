# The paper's stress relaxation (case 4.2) with the top clamped as in the paper: 304SS at 600 C,
# E = 148919 MPa, 104 MPa applied in the first step, then the loaded edge held (its
# work-conjugate displacement fixed). docs/verification.md reports its difference from the
# uniform case.
# Units: m, MPa, h, C.
version: 1
title: 304SS relaxation from 104 MPa at 600 C, clamped top (paper case 4.2)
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
  E: 148919                     # the paper's modulus at 600 C (MPa)
  nu: 0.3
  thickness: 1.0                # m
  temperature: 600              # C
  creep:
    law: ornl-304h              # ORNL Blackburn equations for type 304(H), physics.md 5.1
    alpha: 1.0                  # rate factor (the paper's uncertainty factor; 1 = best estimate)
    hardening: units            # the paper's Blackburn splitting: two Kelvin units + one Maxwell unit
boundary:
  - name: top                   # fixed at the top: ghost layers above y = 0.10 with U = 0
    edge: top
    clamp: true
  - name: bottom                # 104 MPa pulling down on the bottom edge, then held
    edge: bottom
    traction: [0.0, -104.0]
loading:
  - load: {factor: 1.0}         # 104 MPa applied in the first step (the elastic preload)
  - hold: {duration: 1000.0, control: displacement}   # the loaded edge held: stress relaxation (h)
time:
  integrator: exponential       # euler | exponential | implicit
  tolerance: 1.0e-4             # local error, relative to the largest elastic strain
  creep_ratio: 0.1              # max creep-strain increment per step / elastic strain
  first_step: 1.0e-3            # h
  max_step: 50.0                # h
output:
  dir: runs/relaxation_600C_clamped
  times: [1, 10, 100, 1000]     # h (the end of the schedule is always an output time)
  history: {region: body, axis: y}
