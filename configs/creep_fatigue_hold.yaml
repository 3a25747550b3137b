# A creep-fatigue hold schedule: 20 cycles of loading to 104 MPa at 600 C, a 100 h hold with
# the loaded edge held (stress relaxation), and unloading, on the paper's plate with symmetry
# supports. The plate is statically determinate, so each unload leaves it stress-free; the creep
# strain accumulates from cycle to cycle and the hardening units carry the history.
# Units: m, MPa, h, C.
version: 1
title: creep-fatigue holds, 20 cycles of 100 h relaxation at 600 C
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
  - name: left                  # roller: u = 0 on x = 0
    edge: left
    symmetry: true
  - name: top                   # roller: v = 0 on y = 0.10
    edge: top
    symmetry: true
  - name: bottom                # 104 MPa pulling down on the bottom edge, then held
    edge: bottom
    traction: [0.0, -104.0]
loading:
  - load: {factor: 0.0}         # the preload: unloaded at t = 0
  - cycles:
      count: 20                 # number of cycles
      segments:
        - load: {factor: 1.0, ramp: 0.1}                  # to 104 MPa in 0.1 h
        - hold: {duration: 100.0, control: displacement}  # strain hold: relaxation (h)
        - unload: {ramp: 0.1}                             # back to zero load in 0.1 h
        - hold: {duration: 1.0}                           # 1 h at zero load
time:
  integrator: exponential       # euler | exponential | implicit
  tolerance: 1.0e-4             # local error, relative to the largest elastic strain
  creep_ratio: 0.1              # max creep-strain increment per step / elastic strain
  first_step: 1.0e-3            # h
  max_step: 50.0                # h
output:
  dir: runs/creep_fatigue_hold
  times: [100.1, 201.3, 1012.1, 2024.0]   # h: ends of the 1st, 2nd, 10th and 20th holds
  history: {region: body, axis: y}
