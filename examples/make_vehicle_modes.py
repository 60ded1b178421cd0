"""Write examples/vehicle_modes.csv: the modes of a small, synthetic vehicle-body model (not a real car).

The model is a truss of point masses joined by axial springs, held on four suspension springs to the
ground (so it has no rigid-body modes: the bounce and pitch on the suspension are its lowest modes):

* four wheel corners (40 kg each) on the suspension (25 N/mm vertical, 150 N/mm in x and y),
* the powertrain mount attachments fr, fl, rr, rl (6 kg each) on an engine cradle, at the positions of
  mounts 1, 2, 3 and 4 of Park and Singh's Sec. 5.2 powertrain,
* a floor (300 kg), a dash (40 kg) and a roof (60 kg) node,
* the driver's seat (25 kg) on the floor and the steering wheel (6 kg) on a column from the dash.

The frame is the powertrain's (origin at its CG): x forward (a longitudinal engine), y to the left, z up;
the driver sits on the left. Every mode is written (39 of them) with 2 % modal damping, the shapes at the six
nodes the system file names (fr, fl, rr, rl, seat, wheel) in kg^-0.5 (mass-normalised over the whole
model). Run ``python examples/make_vehicle_modes.py`` from the repository root; the test suite checks that
the committed CSV is what this script writes.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import scipy.linalg

# name: (position [m], mass [kg])
NODES: dict[str, tuple[tuple[float, float, float], float]] = {
    "fr": ((0.318, -0.198, -0.094), 6.0),  # mount 1
    "fl": ((0.318, 0.198, -0.094), 6.0),  # mount 2
    "rr": ((-0.318, -0.198, -0.094), 6.0),  # mount 3
    "rl": ((-0.318, 0.198, -0.094), 6.0),  # mount 4
    "corner_fr": ((0.6, -0.75, -0.25), 40.0),
    "corner_fl": ((0.6, 0.75, -0.25), 40.0),
    "corner_rr": ((-2.1, -0.75, -0.25), 40.0),
    "corner_rl": ((-2.1, 0.75, -0.25), 40.0),
    "dash": ((-0.6, 0.0, 0.35), 40.0),
    "floor": ((-1.3, 0.0, -0.15), 300.0),
    "roof": ((-1.4, 0.0, 0.95), 60.0),
    "seat": ((-1.2, 0.37, 0.2), 25.0),
    "wheel": ((-0.75, 0.37, 0.5), 6.0),
}
# Axial springs [N/m] between nodes.
LINKS: list[tuple[str, str, float]] = [
    # the engine cradle: the four attachments, tied to the front corners and to the dash
    ("fl", "fr", 8e6), ("rl", "rr", 8e6), ("fl", "rl", 8e6), ("fr", "rr", 8e6), ("fl", "rr", 5e6),
    ("fl", "corner_fl", 6e6), ("fr", "corner_fr", 6e6), ("rl", "corner_fl", 4e6), ("rr", "corner_fr", 4e6),
    ("rl", "dash", 3e6), ("rr", "dash", 3e6), ("fl", "dash", 2e6), ("fr", "dash", 2e6),
    # the body: corners, floor, dash and roof
    ("corner_fl", "corner_fr", 1.2e7), ("corner_rl", "corner_rr", 1.2e7),
    ("corner_fl", "floor", 2.5e7), ("corner_fr", "floor", 2.5e7),
    ("corner_rl", "floor", 2.5e7), ("corner_rr", "floor", 2.5e7),
    ("corner_fl", "dash", 1.5e7), ("corner_fr", "dash", 1.5e7), ("dash", "floor", 3e7),
    ("dash", "roof", 8e6), ("floor", "roof", 6e6), ("corner_rl", "roof", 6e6), ("corner_rr", "roof", 6e6),
    ("corner_fl", "roof", 3e6), ("corner_fr", "roof", 3e6),
    # the seat on the floor, the steering wheel on its column (from the dash) and on the floor
    ("seat", "floor", 6e5), ("seat", "corner_rl", 1.5e5), ("seat", "corner_fr", 1.5e5), ("seat", "dash", 1e5),
    ("wheel", "dash", 4e5), ("wheel", "roof", 1e5), ("wheel", "corner_fl", 8e4), ("wheel", "floor", 1e5),
]  # fmt: skip
# Suspension springs [N/m] at the corners to the ground: x, y, z.
SUSPENSION = (1.5e5, 1.5e5, 2.5e4)
DAMPING_RATIO = 0.02
WRITTEN = ("fr", "fl", "rr", "rl", "seat", "wheel")


def model() -> tuple[np.ndarray, np.ndarray]:
    """M and K over the node translations (x, y, z per node, NODES order)."""
    names = list(NODES)
    n = 3 * len(names)
    m = np.diag(np.repeat([NODES[k][1] for k in names], 3))
    k = np.zeros((n, n))
    for a, b, stiffness in LINKS:
        d = np.subtract(NODES[b][0], NODES[a][0])
        d /= np.linalg.norm(d)
        block = stiffness * np.outer(d, d)
        ia, ib = 3 * names.index(a), 3 * names.index(b)
        for i, j, sign in ((ia, ia, 1), (ib, ib, 1), (ia, ib, -1), (ib, ia, -1)):
            k[i : i + 3, j : j + 3] += sign * block
    for name in names:
        if name.startswith("corner_"):
            i = 3 * names.index(name)
            k[i : i + 3, i : i + 3] += np.diag(SUSPENSION)
    return m, k


def modes_csv() -> str:
    """The text of examples/vehicle_modes.csv."""
    m, k = model()
    w2, phi = scipy.linalg.eigh(k, m)
    if w2[0] <= 0:
        raise SystemExit("the vehicle model has a free motion; add springs")
    names = list(NODES)
    lines = [
        "# Synthetic vehicle body (examples/make_vehicle_modes.py): every mode of a 13-node point-mass truss on",
        "# its suspension; 2 % modal damping; mass-normalised translations in the powertrain's frame.",
        ",".join(
            ["frequency [Hz]", "damping [1]"]
            + [f"{node}.{axis} [kg^-0.5]" for node in WRITTEN for axis in "xyz"]
        ),
    ]
    for r in range(w2.size):
        # Deterministic sign: the largest written component positive.
        cols = [3 * names.index(node) + a for node in WRITTEN for a in range(3)]
        shape = phi[cols, r]
        shape = shape * np.sign(shape[np.argmax(np.abs(shape))])
        f_hz = np.sqrt(w2[r]) / (2 * np.pi)
        lines.append(",".join([f"{f_hz:.10g}", f"{DAMPING_RATIO:g}"] + [f"{v:.10g}" for v in shape]))
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).with_name("vehicle_modes.csv")
    target.write_text(modes_csv())
    print(f"wrote {target}")
