# Park and Singh Sec. 8.3 (Table 6 input, coupled case): two hydraulic mounts at #1 and #2 (front pair).
# Paper notes item 15: r_y,1 = r_y,3 = -198 mm, r_y,2 = r_y,4 = 198 mm, r_z = -68 mm, phi = 15 deg.
# Rubber mounts: k_a = k_r = 512.95 N/mm, L_k = 2.5 (k_b = 205.18 N/mm), c_a = c_r = 198 N s/m, L_c = 2.5.
# The hydraulic mounts replace only the compressive axis; their shear axes stay k_b, c_b (item 17).
name: Park and Singh Sec. 8.3, two hydraulic mounts, coupled (phi = 15 deg, r_z = -68 mm)
body:
  mass: 276.7 kg
  inertia: {xx: 15.8 kg*m^2, yy: 11.64 kg*m^2, zz: 15.69 kg*m^2, xy: 0, xz: 0, yz: 0}
excitation:
  torque: [1 N*m, 0 N*m, 0 N*m]
mounts:
  - name: "1"
    position: [318 mm, -198 mm, -68 mm]
    orientation: [-15 deg, 0 deg, 0 deg]
    u: {k: 205.18 N/mm, c: 79.2 N*s/m}
    v: {k: 205.18 N/mm, c: 79.2 N*s/m}
    w: {hydraulic: {k_r: 512.95 N/mm, c_r: 198 N*s/m, m_M: 62.8 kg, c_M: 2666 N*s/m, k_M: 436.95 N/mm}}
  - name: "2"
    position: [318 mm, 198 mm, -68 mm]
    orientation: [15 deg, 0 deg, 0 deg]
    u: {k: 205.18 N/mm, c: 79.2 N*s/m}
    v: {k: 205.18 N/mm, c: 79.2 N*s/m}
    w: {hydraulic: {k_r: 512.95 N/mm, c_r: 198 N*s/m, m_M: 62.8 kg, c_M: 2666 N*s/m, k_M: 436.95 N/mm}}
  - name: "3"
    position: [-318 mm, -198 mm, -68 mm]
    orientation: [-15 deg, 0 deg, 0 deg]
    u: {k: 205.18 N/mm, c: 79.2 N*s/m}
    v: {k: 205.18 N/mm, c: 79.2 N*s/m}
    w: {k: 512.95 N/mm, c: 198 N*s/m}
  - name: "4"
    position: [-318 mm, 198 mm, -68 mm]
    orientation: [15 deg, 0 deg, 0 deg]
    u: {k: 205.18 N/mm, c: 79.2 N*s/m}
    v: {k: 205.18 N/mm, c: 79.2 N*s/m}
    w: {k: 512.95 N/mm, c: 198 N*s/m}
