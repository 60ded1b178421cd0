"""Write vehicle_frf.csv: SYNTHETIC 'measured' accelerances of a small vehicle-body model (not a measurement).

The body is a finite-element toy of five point masses (the mount attachments fl, fr, rear, the seat and the
steering wheel) joined by springs (axes turned off the global ones), held to the road by springs at fl, fr and rear, with 2 % modal damping in
every mode. Its accelerances A = −ω² H, H = [K + jωC − ω²M]⁻¹, are written on 2-200 Hz (1 Hz steps) for
every pair of attachment dofs (one direction, plus fl.z/fr.z and fr.z/fl.z both ways to exercise the
reciprocity check) and from every attachment dof to seat.z and wheel.y, each times (1 + ε) with complex
ε of 0.5 % RMS (seeded), as a measurement's scatter. Run from this folder: python synthesise_vehicle_frf.py
"""

from __future__ import annotations

import csv

import numpy as np

NODES = ("fl", "fr", "rear", "seat", "wheel")
MASS = (8.0, 8.0, 10.0, 25.0, 6.0)  # kg
SPRINGS = [  # (i, j, [kx, ky, kz] N/m)
    (0, 1, [2.0e6, 2.6e6, 1.6e6]),
    (0, 2, [1.5e6, 1.2e6, 1.9e6]),
    (1, 2, [1.4e6, 1.8e6, 1.1e6]),
    (2, 3, [8.0e5, 6.0e5, 9.0e5]),
    (0, 3, [5.0e5, 7.0e5, 4.0e5]),
    (0, 4, [6.0e5, 3.0e5, 5.0e5]),
    (1, 4, [4.0e5, 3.5e5, 6.0e5]),
]
GROUND = [(0, [3.0e6, 2.5e6, 3.5e6]), (1, [3.2e6, 2.4e6, 3.3e6]), (2, [2.8e6, 3.1e6, 2.9e6])]
ZETA = 0.02
ATTACH = [f"{n}.{a}" for n in ("fl", "fr", "rear") for a in "xyz"]
TARGETS = ["seat.z", "wheel.y"]


def _turned(stiffness: list[float], angle_deg: float) -> np.ndarray:
    """R diag(k) Rᵀ with R a rotation by angle_deg about (1, 1, 1): a spring whose axes are not global."""
    axis = np.ones(3) / np.sqrt(3.0)
    t = np.radians(angle_deg)
    cross = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    r = np.cos(t) * np.eye(3) + np.sin(t) * cross + (1 - np.cos(t)) * np.outer(axis, axis)
    return r @ np.diag(stiffness) @ r.T


def main() -> None:
    n = 3 * len(NODES)
    m = np.diag(np.repeat(MASS, 3))
    k = np.zeros((n, n))
    for s, (i, j, kk) in enumerate(SPRINGS):
        ks = _turned(kk, 15.0 + 10.0 * s)
        for a, b in ((i, i), (j, j)):
            k[3 * a : 3 * a + 3, 3 * b : 3 * b + 3] += ks
        for a, b in ((i, j), (j, i)):
            k[3 * a : 3 * a + 3, 3 * b : 3 * b + 3] -= ks
    for s, (i, kk) in enumerate(GROUND):
        k[3 * i : 3 * i + 3, 3 * i : 3 * i + 3] += _turned(kk, -20.0 + 15.0 * s)
    lam, phi = np.linalg.eigh(np.linalg.inv(np.sqrt(m)) @ k @ np.linalg.inv(np.sqrt(m)))
    phi = np.linalg.inv(np.sqrt(m)) @ phi  # mass-normalised
    c = m @ phi @ np.diag(2 * ZETA * np.sqrt(lam)) @ phi.T @ m
    f = np.arange(2.0, 201.0, 1.0)
    w = 2 * np.pi * f
    h = np.linalg.inv(k[None] + 1j * w[:, None, None] * c[None] - (w**2)[:, None, None] * m[None])
    index = {f"{node}.{a}": 3 * i + "xyz".index(a) for i, node in enumerate(NODES) for a in "xyz"}
    pairs = [(ATTACH[i], ATTACH[j]) for i in range(len(ATTACH)) for j in range(i, len(ATTACH))]
    pairs.append(("fr.z", "fl.z"))
    pairs += [(t, j) for t in TARGETS for j in ATTACH]
    rng = np.random.default_rng(2026)
    header = ["frequency [Hz]"]
    columns = [f]
    for r, col in pairs:
        eps = (rng.normal(size=f.size) + 1j * rng.normal(size=f.size)) * 0.005 / np.sqrt(2)
        a = -(w**2) * h[:, index[r], index[col]] * (1 + eps)
        header += [f"{r}/{col}.re [m/s^2/N]", f"{r}/{col}.im [m/s^2/N]"]
        columns += [a.real, a.imag]
    with open("vehicle_frf.csv", "w", newline="") as out:
        out.write(
            "# SYNTHETIC accelerances of a five-mass toy vehicle body, 0.5 % noise (synthesise_vehicle_frf.py)\n"
        )
        writer = csv.writer(out, lineterminator="\n")
        writer.writerow(header)
        for row in np.column_stack(columns):
            writer.writerow([f"{v:.7e}" for v in row])


if __name__ == "__main__":
    main()
