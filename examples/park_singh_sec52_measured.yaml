# Mount 1 is fitted at load time to examples/measured_hydromount.csv (synthetic data of the Sec. 5.2
# hydraulic mount with 0.5 % noise; see measured_hydromount.md) with the hydraulic model of Eq. 3.
name: Park and Singh Sec. 5.2 powertrain, mount 1 fitted to measured (synthetic) hydraulic-mount data
body:
  mass: 100.5 kg
  inertia: {xx: 1.65 kg*m^2, yy: 2.43 kg*m^2, zz: 2.54 kg*m^2, xy: 0, xz: 0, yz: 0}
excitation:
  torque: [1 N*m, 0 N*m, 0 N*m]
mounts:
  - name: "1"
    position: [318 mm, -198 mm, -94 mm]
    orientation: [-30 deg, 0 deg, 0 deg]
    u: {k: 112 N/mm, c: 12 N*s/m}
    v: {k: 112 N/mm, c: 12 N*s/m}
    w: {fit: {file: measured_hydromount.csv, model: hydraulic}}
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
