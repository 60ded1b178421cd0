# A badly coupled start for `mountlab optimize` (spec: optimize_coupled_hydraulic.spec.yaml).
# The Park and Singh Sec. 5.2 powertrain with the hydraulic mount at #1 (examples/park_singh_sec52_hydraulic.yaml),
# but the front pair (#1, #2) is raised from -94 mm to -60 mm and stood up from 30 deg to 12 deg: the pair's
# elastic centre is no longer at the CG height (Eq. 38 would need -37 mm at 12 deg) and the hydraulic mount's
# frequency-dependent stiffness couples roll further. The roll mode (26 Hz) has 53 % of its kinetic energy in roll
# (complex modes, Method III) and sits 0.6 Hz from the 800 rpm idle firing frequency of a four-cylinder engine.
name: Coupled four-mount powertrain with a hydraulic mount at 1 (optimisation start)
body:
  mass: 100.5 kg
  inertia: {xx: 1.65 kg*m^2, yy: 2.43 kg*m^2, zz: 2.54 kg*m^2, xy: 0, xz: 0, yz: 0}
excitation:
  torque: [1 N*m, 0 N*m, 0 N*m]
mounts:
  - name: "1"
    position: [318 mm, -198 mm, -60 mm]
    orientation: [-12 deg, 0 deg, 0 deg]
    u: {k: 112 N/mm, c: 12 N*s/m}
    v: {k: 112 N/mm, c: 12 N*s/m}
    w: {hydraulic: {k_r: 512.95 N/mm, c_r: 198 N*s/m, m_M: 62.8 kg, c_M: 2666 N*s/m, k_M: 436.95 N/mm}}
  - name: "2"
    position: [318 mm, 198 mm, -60 mm]
    orientation: [12 deg, 0 deg, 0 deg]
    u: {k: 112 N/mm, c: 12 N*s/m}
    v: {k: 112 N/mm, c: 12 N*s/m}
    w: {k: 280 N/mm, c: 30 N*s/m}
  - name: "3"
    position: [-318 mm, -198 mm, -94 mm]
    orientation: [-30 deg, 0 deg, 0 deg]
    u: {k: 112 N/mm, c: 12 N*s/m}
    v: {k: 112 N/mm, c: 12 N*s/m}
    w: {k: 280 N/mm, c: 30 N*s/m}
  - name: "4"
    position: [-318 mm, 198 mm, -94 mm]
    orientation: [30 deg, 0 deg, 0 deg]
    u: {k: 112 N/mm, c: 12 N*s/m}
    v: {k: 112 N/mm, c: 12 N*s/m}
    w: {k: 280 N/mm, c: 30 N*s/m}
