# Spec for `mountlab optimize examples/optimize_coupled_hydraulic.yaml --spec examples/optimize_coupled_hydraulic.spec.yaml`.
# Three design variables: the front pair's inclination and height (kept mirror-symmetric in y) and the rate of
# the hydraulic mount #1 (whole element: K(s) scaled, its notch frequency kept).
method: mechanical        # complex modes of the frequency-dependent system (Method III)
backend: minimize         # SLSQP from the current design; or differential_evolution (seeded)
seed: 1
maxiter: 40
variables:
  - {mount: "1", kind: orientation, axis: x, bounds: [-45 deg, 0 deg], mirror: "2"}
  - {mount: "1", kind: position, axis: z, bounds: [-120 mm, 0 mm], mirror: "2"}
  - {mount: "1", kind: rate, axis: w, bounds: [0.2, 1.5]}
# Natural-frequency placement: the mode identified with each dof (largest KE fractions, one mode per dof).
bands:
  x: [8 Hz, 13 Hz]
  y: [9 Hz, 18 Hz]
  z: [9 Hz, 19 Hz]
  rx: [15 Hz, 23 Hz]
  ry: [25 Hz, 50 Hz]
  rz: [20 Hz, 40 Hz]
idle: {rpm: 800, cylinders: 4, margin: 2 Hz}     # firing at 26.67 Hz: every body mode 2 Hz away
purity: {rx: 0.95}                                # roll mode: >= 95 % of its kinetic energy in roll
static: {max_deflection: 4 mm, drive_torque: 200 N*m, reverse_torque: 100 N*m}
