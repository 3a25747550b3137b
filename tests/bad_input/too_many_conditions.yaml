# refused: 33 boundary conditions and no particle groups (a 32-bit mask; issue 16: the error names the 33rd condition, not particles.groups)
version: 1
geometry:
  rectangle: {min: [0, 0], max: [0.033, 0.01]}
particles:
  spacing: 0.0005
material:
  plane: stress
  E: 200000
  nu: 0.3
boundary:
  - name: left
    edge: left
    clamp: true
  - name: t0
    edge: {segment: [[0.000, 0.01], [0.001, 0.01]]}
    traction: [0, 10]
  - name: t1
    edge: {segment: [[0.001, 0.01], [0.002, 0.01]]}
    traction: [0, 10]
  - name: t2
    edge: {segment: [[0.002, 0.01], [0.003, 0.01]]}
    traction: [0, 10]
  - name: t3
    edge: {segment: [[0.003, 0.01], [0.004, 0.01]]}
    traction: [0, 10]
  - name: t4
    edge: {segment: [[0.004, 0.01], [0.005, 0.01]]}
    traction: [0, 10]
  - name: t5
    edge: {segment: [[0.005, 0.01], [0.006, 0.01]]}
    traction: [0, 10]
  - name: t6
    edge: {segment: [[0.006, 0.01], [0.007, 0.01]]}
    traction: [0, 10]
  - name: t7
    edge: {segment: [[0.007, 0.01], [0.008, 0.01]]}
    traction: [0, 10]
  - name: t8
    edge: {segment: [[0.008, 0.01], [0.009, 0.01]]}
    traction: [0, 10]
  - name: t9
    edge: {segment: [[0.009, 0.01], [0.010, 0.01]]}
    traction: [0, 10]
  - name: t10
    edge: {segment: [[0.010, 0.01], [0.011, 0.01]]}
    traction: [0, 10]
  - name: t11
    edge: {segment: [[0.011, 0.01], [0.012, 0.01]]}
    traction: [0, 10]
  - name: t12
    edge: {segment: [[0.012, 0.01], [0.013, 0.01]]}
    traction: [0, 10]
  - name: t13
    edge: {segment: [[0.013, 0.01], [0.014, 0.01]]}
    traction: [0, 10]
  - name: t14
    edge: {segment: [[0.014, 0.01], [0.015, 0.01]]}
    traction: [0, 10]
  - name: t15
    edge: {segment: [[0.015, 0.01], [0.016, 0.01]]}
    traction: [0, 10]
  - name: t16
    edge: {segment: [[0.016, 0.01], [0.017, 0.01]]}
    traction: [0, 10]
  - name: t17
    edge: {segment: [[0.017, 0.01], [0.018, 0.01]]}
    traction: [0, 10]
  - name: t18
    edge: {segment: [[0.018, 0.01], [0.019, 0.01]]}
    traction: [0, 10]
  - name: t19
    edge: {segment: [[0.019, 0.01], [0.020, 0.01]]}
    traction: [0, 10]
  - name: t20
    edge: {segment: [[0.020, 0.01], [0.021, 0.01]]}
    traction: [0, 10]
  - name: t21
    edge: {segment: [[0.021, 0.01], [0.022, 0.01]]}
    traction: [0, 10]
  - name: t22
    edge: {segment: [[0.022, 0.01], [0.023, 0.01]]}
    traction: [0, 10]
  - name: t23
    edge: {segment: [[0.023, 0.01], [0.024, 0.01]]}
    traction: [0, 10]
  - name: t24
    edge: {segment: [[0.024, 0.01], [0.025, 0.01]]}
    traction: [0, 10]
  - name: t25
    edge: {segment: [[0.025, 0.01], [0.026, 0.01]]}
    traction: [0, 10]
  - name: t26
    edge: {segment: [[0.026, 0.01], [0.027, 0.01]]}
    traction: [0, 10]
  - name: t27
    edge: {segment: [[0.027, 0.01], [0.028, 0.01]]}
    traction: [0, 10]
  - name: t28
    edge: {segment: [[0.028, 0.01], [0.029, 0.01]]}
    traction: [0, 10]
  - name: t29
    edge: {segment: [[0.029, 0.01], [0.030, 0.01]]}
    traction: [0, 10]
  - name: t30
    edge: {segment: [[0.030, 0.01], [0.031, 0.01]]}
    traction: [0, 10]
  - name: t31
    edge: {segment: [[0.031, 0.01], [0.032, 0.01]]}
    traction: [0, 10]
