# Tolerance study of the Sec. 5.2 hydraulic powertrain: part-to-part rates, a mount position and the mass.
# mountlab study examples/tolerance_study.yaml --out results/ [--samples 1024]
system: park_singh_sec52_hydraulic.yaml     # relative to this file
method: mechanical                          # Method III, as for `mountlab modes`
sampler: {kind: sobol, samples: 65536, seed: 7}
parameters:
  - {field: "mounts[0].w", kind: scale, distribution: normal, sigma: 0.08}    # the hydraulic mount, ±8 % (1 sigma)
  - {field: "mounts[*].u", kind: scale, distribution: uniform, low: 0.85, high: 1.15, common: true}
  - {field: "mounts[2].position.z", kind: offset, distribution: uniform, low: -3 mm, high: 3 mm}
  - {field: "body.mass", kind: scale, distribution: uniform, low: 0.97, high: 1.03}
outputs: [modes, roll_purity, {frf_peak: {dof: rx, band: [5 Hz, 60 Hz], points: 200}}]
requirements:
  - {output: "mode[rx].frequency", within: [23.7 Hz, 25 Hz]}
  - {output: "mode[z].frequency", within: [17.1 Hz, 17.6 Hz]}
  - {output: "roll_purity", above: 0.79}
