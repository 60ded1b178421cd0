# Tolerance study of the load-case powertrain in first-gear drive: part-to-part rates of the four mounts and
# the mass, every variant about the nominal design's drive_1st operating point (solved once).
# mountlab study examples/powertrain_case_study.yaml --out results/
# mountlab report examples/powertrain_load_cases.yaml --study results/ -o out/report.html
system: powertrain_load_cases.yaml          # relative to this file
method: mechanical
case: drive_1st
sampler: {kind: sobol, samples: 4096, seed: 11}
parameters:
  - {field: "mounts['engine'].w", kind: scale, distribution: normal, sigma: 0.08}        # hydromount, ±8 % (1 sigma)
  - {field: "mounts['transmission'].w", kind: scale, distribution: normal, sigma: 0.08}
  - {field: "mounts['front'].w", kind: scale, distribution: uniform, low: 0.9, high: 1.1}  # torque rods, ±10 %
  - {field: "mounts['rear'].w", kind: scale, distribution: uniform, low: 0.9, high: 1.1}
  - {field: "body.mass", kind: scale, distribution: uniform, low: 0.97, high: 1.03}
outputs: [modes, roll_purity]
requirements:
  - {output: "mode[rx].frequency", within: [23.2 Hz, 24 Hz]}
  - {output: "mode[y].frequency", within: [26.8 Hz, 29 Hz]}     # the fore-aft mode on the rear rod's stop
  - {output: "roll_purity", above: 0.5}
