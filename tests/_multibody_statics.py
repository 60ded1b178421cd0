"""An independent static model of several rigid bodies on mounts, for the operating-point tests.

Written from the model statement alone (README, "Load cases and operating points" and "Several bodies")
with scipy's Rotation, not with mountlab's solver: body i at pose (c_i, rotation vector θ_i) moves a point
at p to x = cg_i + c_i + R_i (p − cg_i); a mount between A and B (or the ground, x_B = p) deflects by
δ = Eᵀ (x_A − x_B) along its file axes E (fixed to the base); F = E f(δ) acts on B at x_B and −F on A at
x_A; a torque rod's rotation vector is s v₀ + t w₀ (no spin about its axis u₀), and its two moment
equations are the components along v₀ and w₀.
"""

from __future__ import annotations

import textwrap
from collections.abc import Callable

import numpy as np
from scipy.optimize import root
from scipy.spatial.transform import Rotation

from mountlab.model.curves import StopCurve
from mountlab.model.elements import KelvinVoigt
from mountlab.model.system import System

G = 9.80665  # [m/s²]


def _force(curve: object, element: object, d: float) -> float:
    """f(δ) of one axis: the stop form k δ + k₊ (δ − c₊)₊ − k₋ (−δ − c₋)₊, or linear at the element's k."""
    if curve is None:
        assert isinstance(element, KelvinVoigt)
        return float(element.k) * d
    assert isinstance(curve, StopCurve)
    f = curve.rate * d
    if curve.positive is not None:
        f += curve.positive.rate * max(d - curve.positive.clearance, 0.0)
    if curve.negative is not None:
        f -= curve.negative.rate * max(-d - curve.negative.clearance, 0.0)
    return f


class Statics:
    """The residual of every body's equilibrium under dead loads (n_bodies, 6) at the CGs."""

    def __init__(self, system: System, loads: np.ndarray) -> None:
        self.bodies = system.bodies
        self.names = [b.name for b in self.bodies]
        self.rods = {rod.name for rod in system.torque_rods}
        self.loads = np.asarray(loads, dtype=float)
        self.mounts = []
        for mount in system.mounts:
            a, b = mount.connects if mount.connects is not None else (self.names[0], "ground")
            self.mounts.append(
                (
                    self.names.index(a),
                    None if b == "ground" else self.names.index(b),
                    np.asarray(mount.position),
                    np.asarray(mount.rotation),
                    [
                        (lambda d, c=c, e=e: _force(c, e, d))
                        for c, e in zip(mount.curves, mount.elements, strict=True)
                    ],
                )
            )

    def unknowns(self) -> int:
        return sum(5 if b.name in self.rods else 6 for b in self.bodies)

    def poses(self, x: np.ndarray) -> list[tuple[np.ndarray, Rotation]]:
        out, k = [], 0
        for body in self.bodies:
            if body.name in self.rods:
                c, (s, t) = x[k : k + 3], x[k + 3 : k + 5]
                out.append((c, Rotation.from_rotvec(s * body.axes[:, 1] + t * body.axes[:, 2])))
                k += 5
            else:
                out.append((x[k : k + 3], Rotation.from_rotvec(x[k + 3 : k + 6])))
                k += 6
        return out

    def wrenches(self, poses: list[tuple[np.ndarray, Rotation]]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Force and moment about the moved CG on every body (n_bodies, 3) each, and the deflections."""
        force = self.loads[:, :3].copy()
        moment = self.loads[:, 3:].copy()
        deflections = []
        for a, b, p, e, curves in self.mounts:
            arm_a = poses[a][1].apply(p - self.bodies[a].cg)
            x_a = self.bodies[a].cg + poses[a][0] + arm_a
            if b is None:
                x_b, arm_b = p, None
            else:
                arm_b = poses[b][1].apply(p - self.bodies[b].cg)
                x_b = self.bodies[b].cg + poses[b][0] + arm_b
            d = e.T @ (x_a - x_b)
            f = e @ np.array([curve(float(v)) for curve, v in zip(curves, d, strict=True)])
            deflections.append(d)
            force[a] -= f
            moment[a] -= np.cross(arm_a, f)
            if b is not None:
                force[b] += f
                moment[b] += np.cross(arm_b, f)
        return force, moment, np.array(deflections)

    def residual(self, x: np.ndarray) -> np.ndarray:
        force, moment, _ = self.wrenches(self.poses(x))
        rows = []
        for i, body in enumerate(self.bodies):
            rows.append(force[i])
            rows.append(body.axes[:, 1:].T @ moment[i] if body.name in self.rods else moment[i])
        return np.concatenate(rows)

    def solve(self) -> tuple[np.ndarray, np.ndarray]:
        """The poses (n_bodies, 6: c and the global rotation vector) and the deflections (n_mounts, 3)."""
        scale = np.concatenate(
            [np.r_[np.ones(3), 0.1 * np.ones(2 if b.name in self.rods else 3)] for b in self.bodies]
        )
        fun: Callable[[np.ndarray], np.ndarray] = lambda y: self.residual(y * scale) / 1e3  # noqa: E731
        solution = root(fun, np.zeros(self.unknowns()), method="hybr", options={"xtol": 1e-15})
        assert solution.success, solution.message
        x = solution.x * scale
        poses = self.poses(x)
        assert np.linalg.norm(self.residual(x)) < 1e-8 * max(np.abs(self.loads).max(), 1.0)
        out = np.array([np.r_[c, r.as_rotvec()] for c, r in poses])
        return out, self.wrenches(poses)[2]


def chain_file(k1: float = 200.0, k2: float = 800.0, extra: str = "") -> str:
    """m1 = 120 kg on four vertical mounts of k1/4 [N/mm] each on m2 = 40 kg on four of k2/4 to ground."""
    quarter1, quarter2 = k1 / 4, k2 / 4

    def mounts(name: str, connects: str, z: int, k: float) -> str:
        lines = []
        for j, (x, y) in enumerate(((300, 200), (300, -200), (-300, 200), (-300, -200))):
            lines.append(
                f"  - {{name: {name}{j}, connects: {connects}, position: [{x} mm, {y} mm, {z} mm], "
                f"u: {{k: {k} N/mm}}, v: {{k: {k} N/mm}}, w: {{k: {k} N/mm}}}}"
            )
        return "\n".join(lines)

    inertia = "{xx: 2 kg*m^2, yy: 3 kg*m^2, zz: 4 kg*m^2, xy: 0 kg*m^2, xz: 0 kg*m^2, yz: 0 kg*m^2}"
    return (
        textwrap.dedent(
            f"""\
            bodies:
              - {{name: top, mass: 120 kg, inertia: {inertia}, cg: [0 mm, 0 mm, 300 mm]}}
              - {{name: bottom, mass: 40 kg, inertia: {inertia}, cg: [0 mm, 0 mm, 0 mm]}}
            gravity: [0 m/s^2, 0 m/s^2, -9.80665 m/s^2]
            load_cases:
              - name: curb
              - name: push
                force: [0 N, 0 N, -500 N]
                body: bottom
            {extra}
            mounts:
            """
        )
        + mounts("upper", "[top, bottom]", 150, quarter1)
        + "\n"
        + mounts("lower", "[bottom, ground]", -150, quarter2)
        + "\n"
    )
