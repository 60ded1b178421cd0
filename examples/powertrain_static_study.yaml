# Static deflections of the load-case powertrain under part-to-part tolerances: every variant's own
# exact-kinematics equilibrium in each of its five load cases, on the mounts' curves and stops (a rate
# tolerance scales the axis's curve with it).
# mountlab study examples/powertrain_static_study.yaml --out results/
system: powertrain_load_cases.yaml          # relative to this file
method: mechanical
sampler: {kind: sobol, samples: 4096, seed: 5}
parameters:
  - {field: "mounts['engine'].*", kind: scale, distribution: normal, sigma: 0.08}         # ±8 % (1 sigma)
  - {field: "mounts['transmission'].*", kind: scale, distribution: normal, sigma: 0.08}
  - {field: "mounts['front'].w", kind: scale, distribution: uniform, low: 0.85, high: 1.15}  # torque rods
  - {field: "mounts['rear'].w", kind: scale, distribution: uniform, low: 0.85, high: 1.15}
  - {field: "body.mass", kind: scale, distribution: uniform, low: 0.97, high: 1.03}
outputs: [static]
requirements:
  - {output: "static[curb].engine.w", within: [-6 mm, -3 mm]}           # the engine mount's static sag
  - {output: "static[drive_1st].rear.w", below: 4.8 mm}                 # the rear rod 0.8 mm into its stop
  - {output: "static[cornering].engine.u", above: -4.2 mm}              # lateral travel of the engine mount
