# The Sec. 5.2 powertrain (Park and Singh, as in park_singh_sec52_rubber.yaml) on a flexible vehicle body
# given by its modes. The body is SYNTHETIC, not a measured car: vehicle_modes.csv holds every mode
# (39, 1.9-338 Hz, 2 % modal damping) of a 13-node point-mass truss on its suspension written by
# examples/make_vehicle_modes.py (its docstring describes the model). Frame: the powertrain's CG is the
# origin, x forward, y to the left, z up. Each mount sits at a receiver node and sees that node's
# translation only; the targets are the driver's seat (vertical) and the steering wheel (lateral).
name: Sec. 5.2 powertrain on a synthetic flexible vehicle body
bodies:
  - name: powertrain
    mass: 100.5 kg
    inertia: {xx: 1.65 kg*m^2, yy: 2.43 kg*m^2, zz: 2.54 kg*m^2, xy: 0, xz: 0, yz: 0}
    cg: [0 mm, 0 mm, 0 mm]
  - name: vehicle
    modal:
      file: vehicle_modes.csv
      nodes:
        fr: [318 mm, -198 mm, -94 mm]
        fl: [318 mm, 198 mm, -94 mm]
        rr: [-318 mm, -198 mm, -94 mm]
        rl: [-318 mm, 198 mm, -94 mm]
        seat: [-1200 mm, 370 mm, 200 mm]
        wheel: [-750 mm, 370 mm, 500 mm]
excitation:
  torque: [1 N*m, 0 N*m, 0 N*m]
mounts:
  - name: "1"
    connects: [powertrain, vehicle.fr]
    position: [318 mm, -198 mm, -94 mm]
    orientation: [-30 deg, 0 deg, 0 deg]
    u: {k: 112 N/mm, c: 12 N*s/m}
    v: {k: 112 N/mm, c: 12 N*s/m}
    w: {k: 280 N/mm, c: 30 N*s/m}
  - name: "2"
    connects: [powertrain, vehicle.fl]
    position: [318 mm, 198 mm, -94 mm]
    orientation: [30 deg, 0 deg, 0 deg]
    u: {k: 112 N/mm, c: 12 N*s/m}
    v: {k: 112 N/mm, c: 12 N*s/m}
    w: {k: 280 N/mm, c: 30 N*s/m}
  - name: "3"
    connects: [powertrain, vehicle.rr]
    position: [-318 mm, -198 mm, -94 mm]
    orientation: [-30 deg, 0 deg, 0 deg]
    u: {k: 112 N/mm, c: 12 N*s/m}
    v: {k: 112 N/mm, c: 12 N*s/m}
    w: {k: 280 N/mm, c: 30 N*s/m}
  - name: "4"
    connects: [powertrain, vehicle.rl]
    position: [-318 mm, 198 mm, -94 mm]
    orientation: [30 deg, 0 deg, 0 deg]
    u: {k: 112 N/mm, c: 12 N*s/m}
    v: {k: 112 N/mm, c: 12 N*s/m}
    w: {k: 280 N/mm, c: 30 N*s/m}
targets: {seat_z: vehicle.seat.z, wheel_y: vehicle.wheel.y}
