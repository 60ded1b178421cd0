# Engine shake with rubber mounts only: compare with examples/engine_shake.yaml (hydraulic mount at 1).
name: Park and Singh Sec. 5.2 powertrain, rubber mounts, engine shake (base excitation)
body:
  mass: 100.5 kg
  inertia: {xx: 1.65 kg*m^2, yy: 2.43 kg*m^2, zz: 2.54 kg*m^2, xy: 0, xz: 0, yz: 0}
excitation:
  base: {acceleration: [0 m/s^2, 0 m/s^2, 1 m/s^2]}   # the road: 1 m/s^2 vertical, harmonic
mounts:
  - name: "1"
    position: [318 mm, -198 mm, -94 mm]
    orientation: [-30 deg, 0 deg, 0 deg]
    u: {k: 112 N/mm, c: 12 N*s/m}
    v: {k: 112 N/mm, c: 12 N*s/m}
    w: {k: 280 N/mm, c: 30 N*s/m}
  - name: "2"
    position: [318 mm, 198 mm, -94 mm]
    orientation: [30 deg, 0 deg, 0 deg]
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
