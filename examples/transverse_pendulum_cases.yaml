# A transverse powertrain in a pendulum layout (issue 12): two mounts on the torque roll axis carry the
# weight, a torque rod at the bottom takes the drive torque, and everything sits on a subframe with four
# bushings to the body. The crankshaft lies along y; the roll axis (M⁻¹ [0; T] for a torque about y) runs
# through the CG tilted 2.5 deg towards -x, and the two mounts sit on it, 50 mm above the CG.
# This copy adds gravity and three load cases (operating points of several bodies): every body's weight
# (the torque rod's too), the drive-torque reaction in first gear on the powertrain, and 0.8 g braking
# (the vehicle's deceleration loads every body); the upper mounts' fore-aft axes have snubbers.
name: transverse powertrain, pendulum layout on a subframe, with load cases
gravity: [0 m/s^2, 0 m/s^2, -9.80665 m/s^2]
load_cases:
  - name: curb
  - name: drive_1st
    torque: [0 N*m, 600 N*m, 0 N*m]
    body: powertrain
  - name: braking
    acceleration: [-7.85 m/s^2, 0 m/s^2, 0 m/s^2]
bodies:
  - name: powertrain
    mass: 185 kg
    inertia: {xx: 9.1 kg*m^2, yy: 5.2 kg*m^2, zz: 8.3 kg*m^2, xy: 0.4 kg*m^2, xz: 0 kg*m^2, yz: 0 kg*m^2}
    cg: [0 mm, 0 mm, 0 mm]
  - name: subframe
    mass: 32 kg
    inertia: {xx: 1.4 kg*m^2, yy: 0.7 kg*m^2, zz: 1.9 kg*m^2, xy: 0 kg*m^2, xz: 0 kg*m^2, yz: 0 kg*m^2}
    cg: [-120 mm, 0 mm, -280 mm]
excitation:
  torque: [0 N*m, 1 N*m, 0 N*m]
  body: powertrain
mounts:
  - name: engine
    connects: [powertrain, subframe]
    position: [-15.4 mm, 349.7 mm, 50 mm]
    u: {k: 180 N/mm, c: 150 N*s/m, curve: {rate: 180 N/mm, stops: {positive: {clearance: 5 mm, rate: 1800 N/mm}, negative: {clearance: 5 mm, rate: 1800 N/mm}}}}
    v: {k: 120 N/mm, c: 100 N*s/m}
    w: {k: 250 N/mm, c: 200 N*s/m}
  - name: transmission
    connects: [powertrain, subframe]
    position: [15.4 mm, -349.7 mm, 50 mm]
    u: {k: 180 N/mm, c: 150 N*s/m, curve: {rate: 180 N/mm, stops: {positive: {clearance: 5 mm, rate: 1800 N/mm}, negative: {clearance: 5 mm, rate: 1800 N/mm}}}}
    v: {k: 120 N/mm, c: 100 N*s/m}
    w: {k: 250 N/mm, c: 200 N*s/m}
  - {name: front_left, connects: [subframe, ground], position: [150 mm, 420 mm, -300 mm], u: {k: 1500 N/mm, c: 600 N*s/m}, v: {k: 1500 N/mm, c: 600 N*s/m}, w: {k: 900 N/mm, c: 400 N*s/m}}
  - {name: front_right, connects: [subframe, ground], position: [150 mm, -420 mm, -300 mm], u: {k: 1500 N/mm, c: 600 N*s/m}, v: {k: 1500 N/mm, c: 600 N*s/m}, w: {k: 900 N/mm, c: 400 N*s/m}}
  - {name: rear_left, connects: [subframe, ground], position: [-450 mm, 420 mm, -300 mm], u: {k: 1500 N/mm, c: 600 N*s/m}, v: {k: 1500 N/mm, c: 600 N*s/m}, w: {k: 900 N/mm, c: 400 N*s/m}}
  - {name: rear_right, connects: [subframe, ground], position: [-450 mm, -420 mm, -300 mm], u: {k: 1500 N/mm, c: 600 N*s/m}, v: {k: 1500 N/mm, c: 600 N*s/m}, w: {k: 900 N/mm, c: 400 N*s/m}}
torque_rods:
  - name: lower_rod
    connects: [powertrain, subframe]
    ends: [[-150 mm, 0 mm, -220 mm], [-420 mm, 0 mm, -250 mm]]   # on the powertrain, on the subframe
    mass: 1.4 kg                                                 # slender-rod inertia m L^2/12
    bushings:
      - {u: {k: 900 N/mm, c: 300 N*s/m}, v: {k: 150 N/mm, c: 50 N*s/m}, w: {k: 150 N/mm, c: 50 N*s/m}}
      - {u: {k: 900 N/mm, c: 300 N*s/m}, v: {k: 150 N/mm, c: 50 N*s/m}, w: {k: 150 N/mm, c: 50 N*s/m}}
