# A powertrain on three mounts on a vehicle body given by measured FRFs (issue 13). The FRFs are
# SYNTHETIC: accelerances of a five-mass toy body with 0.5 % scatter, written by synthesise_vehicle_frf.py
# (not a measurement). Coupled by frequency-based substructuring (LM-FBS) in Method I: frf (direct) and paths.
name: powertrain on a measured vehicle body (synthetic FRFs)
bodies:
  - name: powertrain
    mass: 185 kg
    inertia: {xx: 6 kg*m^2, yy: 7 kg*m^2, zz: 5 kg*m^2, xy: 0.3 kg*m^2, xz: 0.1 kg*m^2, yz: 0.2 kg*m^2}
    cg: [0 mm, 0 mm, 0 mm]
  - name: vehicle
    frf:
      file: vehicle_frf.csv
      nodes:
        fl: [300 mm, -350 mm, -100 mm]
        fr: [300 mm, 350 mm, -100 mm]
        rear: [-350 mm, 20 mm, -150 mm]
        seat: [-1200 mm, 400 mm, 200 mm]
        wheel: [-700 mm, 380 mm, 450 mm]
excitation:
  torque: [1 N*m, 0 N*m, 0 N*m]
mounts:
  - name: front_left
    connects: [powertrain, vehicle.fl]
    position: [300 mm, -350 mm, -100 mm]
    u: {k: 240 N/mm, c: 150 N*s/m}
    v: {k: 180 N/mm, c: 110 N*s/m}
    w: {k: 400 N/mm, c: 260 N*s/m}
  - name: front_right
    connects: [powertrain, vehicle.fr]
    position: [300 mm, 350 mm, -100 mm]
    u: {k: 240 N/mm, c: 150 N*s/m}
    v: {k: 180 N/mm, c: 110 N*s/m}
    w: {k: 400 N/mm, c: 260 N*s/m}
  - name: rear
    connects: [powertrain, vehicle.rear]
    position: [-350 mm, 20 mm, -150 mm]
    u: {k: 300 N/mm, c: 200 N*s/m}
    v: {k: 120 N/mm, c: 90 N*s/m}
    w: {k: 150 N/mm, c: 100 N*s/m}
targets: {seat_z: vehicle.seat.z, wheel_y: vehicle.wheel.y}
