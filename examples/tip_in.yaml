name: Tip-in in first gear (the load-case powertrain; a 0-to-1450 N*m drive-torque ramp in 80 ms)
# Axes: x along the crankshaft (to the vehicle's right), y forward, z up; positions relative to the CG.
# The upper mounts have fore-aft (v) snubbers after 6 mm.
# The front and rear roll restrictors are torque-rod bushings with their w axis fore-aft (orientation
# -90 deg about x: u = x, v = -z, w = y); their snubbers close after 4 mm (the rear one after 6 mm in rebound).
body:
  mass: 190 kg
  inertia: {xx: 8.2 kg*m^2, yy: 11.5 kg*m^2, zz: 10.8 kg*m^2, xy: -0.4 kg*m^2, xz: 0.6 kg*m^2, yz: 0.3 kg*m^2}
excitation:
  torque: [1 N*m, 0 N*m, 0 N*m]          # unit drive-torque reaction about the crankshaft: the transient generator scales it
gravity: [0 m/s^2, 0 m/s^2, -9.80665 m/s^2]
load_cases:
  - name: curb                           # weight only
  - name: drive_1st                      # full-load first gear: drive-torque reaction and 0.45 g launch
    torque: [1600 N*m, 0 N*m, 0 N*m]
    acceleration: [0 m/s^2, 4.4 m/s^2, 0 m/s^2]
  - name: reverse                        # full-load reverse gear
    torque: [-1500 N*m, 0 N*m, 0 N*m]
    acceleration: [0 m/s^2, -2.5 m/s^2, 0 m/s^2]
  - name: braking                        # 0.8 g braking: the vehicle decelerates along -y
    acceleration: [0 m/s^2, -7.845 m/s^2, 0 m/s^2]
  - name: cornering                      # 0.8 g lateral acceleration along x
    acceleration: [7.845 m/s^2, 0 m/s^2, 0 m/s^2]
mounts:
  - name: engine
    position: [400 mm, 20 mm, 170 mm]
    orientation: [0 deg, 0 deg, 0 deg]
    u: {k: 90 N/mm, c: 80 N*s/m, curve: {rate: 90 N/mm, stops: {positive: {clearance: 4 mm, rate: 900 N/mm}, negative: {clearance: 4 mm, rate: 900 N/mm}}}}
    v: {k: 120 N/mm, c: 100 N*s/m, curve: {rate: 120 N/mm, stops: {positive: {clearance: 6 mm, rate: 1200 N/mm}, negative: {clearance: 6 mm, rate: 1200 N/mm}}}}
    w:
      hydraulic: {k_r: 215 N/mm, c_r: 150 N*s/m, m_M: 40 kg, c_M: 1500 N*s/m, k_M: 200 N/mm}
      curve: {file: powertrain_engine_w.csv}
  - name: transmission
    position: [-350 mm, 0 mm, 200 mm]
    orientation: [0 deg, 0 deg, 0 deg]
    u: {k: 100 N/mm, c: 90 N*s/m, curve: {rate: 100 N/mm, stops: {positive: {clearance: 4 mm, rate: 1000 N/mm}, negative: {clearance: 4 mm, rate: 1000 N/mm}}}}
    v: {k: 100 N/mm, c: 90 N*s/m, curve: {rate: 100 N/mm, stops: {positive: {clearance: 6 mm, rate: 1000 N/mm}, negative: {clearance: 6 mm, rate: 1000 N/mm}}}}
    w: {k: 280 N/mm, c: 200 N*s/m, curve: {file: powertrain_trans_w.csv}}
  - name: front
    position: [50 mm, 300 mm, -180 mm]
    orientation: [-90 deg, 0 deg, 0 deg]
    u: {k: 40 N/mm, c: 30 N*s/m}
    v: {k: 40 N/mm, c: 30 N*s/m}
    w: {k: 240 N/mm, c: 150 N*s/m, curve: {rate: 200 N/mm, stops: {positive: {clearance: 4 mm, rate: 2000 N/mm}, negative: {clearance: 4 mm, rate: 2000 N/mm}}}}
  - name: rear
    position: [0 mm, -280 mm, -200 mm]
    orientation: [-90 deg, 0 deg, 0 deg]
    u: {k: 40 N/mm, c: 30 N*s/m}
    v: {k: 40 N/mm, c: 30 N*s/m}
    w:
      k: 280 N/mm
      c: 180 N*s/m
      curve: {rate: 240 N/mm, stops: {positive: {clearance: 4 mm, rate: 2000 N/mm}, negative: {clearance: 6 mm, rate: 2000 N/mm}}}
