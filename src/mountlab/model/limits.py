"""Physical ranges that every system file is checked against at load time.

Values outside them are almost always a unit slip (mm read as m, N/mm as N/m, a missing exponent) and
give results that are NaN or meaningless in double precision. The bounds keep every term of the
assembled matrices, and the state matrix of Methods II and III (entries up to k/m and c/m), below 1e18,
so that products such as ω² m and (c/m)² stay far from overflow and the free-motion check's ratio test
(1e-6) is meaningful.
"""

from __future__ import annotations

__all__ = [
    "MAX_AMPLITUDE",
    "MAX_BASE_ACCELERATION",
    "MAX_BASE_ANGULAR_ACCELERATION",
    "MAX_DAMPING",
    "MAX_FORCE",
    "MAX_INERTIA",
    "MAX_MASS",
    "MAX_OPERATING_DEFLECTION",
    "MAX_OPERATING_ROTATION",
    "MAX_POSITION",
    "MAX_STIFFNESS",
    "MAX_TORQUE",
    "MIN_INERTIA",
    "MIN_MASS",
    "MIN_POSITION",
]

# Largest |coordinate| of a mount position, CG or force point [m]: 1 km.
MAX_POSITION = 1.0e3
# Smallest non-zero |coordinate| [m]: 1 nm; smaller is written 0 (or is a unit slip).
MIN_POSITION = 1.0e-9
# Body (and inertia-track) mass range [kg]: 1 mg to 1,000,000 t.
MIN_MASS = 1.0e-6
MAX_MASS = 1.0e9
# Range of the principal moments of inertia [kg m^2]: MIN_MASS (1 mm)^2 to MAX_MASS (1 km)^2; products
# of inertia are bounded by MAX_INERTIA in magnitude.
MIN_INERTIA = 1.0e-12
MAX_INERTIA = 1.0e15
# Largest stiffness of one element [N/m] (a steel block of 1 m^2 on 1 m is 2e11 N/m).
MAX_STIFFNESS = 1.0e12
# Largest viscous damping of one element [N s/m].
MAX_DAMPING = 1.0e9
# Largest excitation force [N] and torque [N m].
MAX_FORCE = 1.0e9
MAX_TORQUE = 1.0e9

# Largest displacement amplitude of an amplitude-dependent element [m]: 100 mm, beyond any mount's travel.
MAX_AMPLITUDE = 0.1
# Largest mount deflection at an operating point [m]: 100 mm. Beyond it the loads or curves are not those of
# a mount (a unit slip, a load 10^3 too large), whatever the curve's extrapolation says.
MAX_OPERATING_DEFLECTION = 0.1
# Largest body rotation at an operating point [rad]: 0.5 rad (29 deg), far beyond what mounts allow.
MAX_OPERATING_ROTATION = 0.5
# Largest base (ground) acceleration [m/s²] (100 g) and angular acceleration [rad/s²], harmonic amplitudes
# and history samples alike: beyond them a unit slip is far more likely than a real road or shaker input.
MAX_BASE_ACCELERATION = 1.0e3
MAX_BASE_ANGULAR_ACCELERATION = 1.0e4
