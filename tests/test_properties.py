"""Tier 3 at scale: the invariants of issue 9 ("Property tests and fuzzing"), 400 derandomised
hypothesis examples each.

Systems are small (3 to 5 mounts) and built through the model objects (Body, Mount, KelvinVoigt,
Hydraulic, Maxwell, TransferFunction, ...); hypothesis draws the layout's structure (number of mounts,
the element kind on every axis) and a seed for ``np.random.default_rng``, which draws the values. The
expected values are physics, not the code under test: symmetric matrices (Maxwell-Betti reciprocity),
Method III condensed back to Method I's dynamic stiffness, non-negative input power for passive elements,
energy fractions that partition the kinetic energy, frequencies that do not depend on how the system is
placed in space or in which units it is written, and biorthonormal eigenvectors recomputed here from
the pencil.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

import mountlab
from mountlab.analysis._complex import eigensolution
from mountlab.assembly import dynamic_stiffness_matrix, extended_system, mass_matrix, stiffness_matrix
from mountlab.model import (
    Body,
    Element,
    Excitation,
    Hydraulic,
    Hysteretic,
    KelvinVoigt,
    Maxwell,
    Mount,
    System,
    Table,
    TransferFunction,
    orientation_angles,
    rotation_xyz,
)
from test_invariants import random_rotation  # a uniformly random proper rotation from a seed

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

# 400 examples per invariant (issue 9), the same ones on every run (STYLE.md, Tests). No deadline: the
# first example of a session pays for imports, and a shared 2-core machine makes per-example timing noisy.
PROPERTY = settings(max_examples=400, derandomize=True, deadline=None, database=None)

# Element kinds per method: "mechanical" needs an analogous mechanical model (no tf, table, hysteretic),
# "tf-paper" a denominator of order 0 or 2 (no Maxwell), "direct" takes everything.
KINDS = {
    "direct": ("kv", "hydraulic", "maxwell", "tf", "hysteretic", "table"),
    "mechanical": ("kv", "hydraulic", "maxwell"),
    "tf": ("kv", "hydraulic", "maxwell", "tf"),
    "tf-paper": ("kv", "hydraulic", "tf"),
    "file": ("kv", "hydraulic"),  # what to_yaml writes
}
TABLE_F_HZ = np.array([0.01, 1.0, 10.0, 100.0, 1e4])  # covers every frequency used below


@dataclasses.dataclass(frozen=True)
class Layout:
    """A random mounting system: SI values, and the element kind on each mount axis."""

    mass: float
    inertia: FloatArray
    positions: FloatArray  # (n, 3) m, relative to the CG
    angles: FloatArray  # (n, 3) rad, R = Rz Ry Rx
    kinds: tuple[tuple[str, str, str], ...]
    values: tuple[tuple[dict[str, float], ...], ...]  # element parameters per mount and axis

    def element(self, i: int, a: int) -> Element:
        kind, p = self.kinds[i][a], self.values[i][a]
        if kind == "kv":
            return KelvinVoigt(p["k"], p["c"])
        if kind == "hydraulic":
            return Hydraulic(k_r=p["k"], c_r=p["c"], m_M=p["m_M"], c_M=p["c_M"], k_M=p["k_M"])
        if kind == "maxwell":
            return Maxwell(p["k"], tuple((p[f"k{b}"], p[f"c{b}"]) for b in range(int(p["branches"]))))
        if kind == "tf":
            # A passive K(s) of second order over second order: Eq. 3's form, given as coefficients only.
            rational = Hydraulic(p["k"], p["c"], p["m_M"], p["c_M"], p["k_M"]).transfer_function()
            return TransferFunction.from_coefficients(rational.num * 1.0, rational.den * 1.0)
        if kind == "hysteretic":
            return Hysteretic(p["k"], p["eta"])
        assert kind == "table"
        return Table(TABLE_F_HZ, p["k"] * np.array([1.0, 1.05, 1.2, 1.5, 2.0]), p["c"] / (1 + TABLE_F_HZ))


def _values(rng: np.random.Generator, kind: str) -> dict[str, float]:
    k = float(rng.uniform(5e4, 5e5))
    p = {"k": k, "c": float(rng.uniform(10.0, 300.0))}
    if kind in ("hydraulic", "tf"):
        p |= {
            "m_M": float(rng.uniform(10.0, 100.0)),
            "c_M": float(rng.uniform(500.0, 5000.0)),
            "k_M": float(rng.uniform(0.3, 1.0) * k),
        }
    elif kind == "maxwell":
        n = int(rng.integers(1, 3))
        p["branches"] = float(n)
        for b in range(n):
            kb = float(rng.uniform(0.1, 0.6) * k)
            p[f"k{b}"], p[f"c{b}"] = kb, kb * float(10 ** rng.uniform(-3.0, -1.0))  # τ from 1 to 100 ms
    elif kind == "hysteretic":
        p["eta"] = float(rng.uniform(0.01, 0.3))
    return p


def _inertia(rng: np.random.Generator) -> FloatArray:
    """Q diag(p) Qᵀ with principal moments in [1.2, 2] kg m² (so the triangle inequality holds)."""
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    tensor = q @ np.diag(rng.uniform(1.2, 2.0, size=3)) @ q.T
    return np.asarray(0.5 * (tensor + tensor.T), dtype=float)  # exactly symmetric (Body does not check)


@st.composite
def layouts(draw: st.DrawFn, method: str = "direct", max_mounts: int = 5) -> Layout:
    n = draw(st.integers(3, max_mounts))
    kind = st.sampled_from(KINDS[method])
    kinds = tuple(draw(st.tuples(kind, kind, kind)) for _ in range(n))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    return Layout(
        mass=float(rng.uniform(50.0, 300.0)),
        inertia=_inertia(rng),
        positions=rng.uniform(-0.4, 0.4, size=(n, 3)),
        angles=rng.uniform(-np.pi, np.pi, size=(n, 3)),
        kinds=kinds,
        values=tuple(tuple(_values(rng, k) for k in axis_kinds) for axis_kinds in kinds),
    )


def build(layout: Layout, rotation: FloatArray | None = None) -> System:
    """The layout as a System; with ``rotation`` Q, the whole system rigidly rotated by Q."""
    q = np.eye(3) if rotation is None else rotation
    mounts = tuple(
        Mount(
            name=f"m{i}",
            position=q @ layout.positions[i],
            rotation=q @ rotation_xyz(layout.angles[i]),
            elements=(layout.element(i, 0), layout.element(i, 1), layout.element(i, 2)),
        )
        for i in range(len(layout.positions))
    )
    inertia = q @ layout.inertia @ q.T
    return System(body=Body(layout.mass, 0.5 * (inertia + inertia.T)), mounts=mounts)


def unit_load(i: int) -> Excitation:
    """A unit force (i < 3) or unit torque (i >= 3) along dof i, at the CG."""
    e = np.eye(3)[i % 3]
    return Excitation(force=e) if i < 3 else Excitation(torque=e)


def is_passive(element: Element, omega: FloatArray) -> bool:
    return bool(np.all(element.dynamic_stiffness(omega).imag >= 0.0))


OMEGA = 2 * np.pi * np.array([0.3, 3.0, 11.0, 27.0, 80.0, 400.0])  # rad/s, below, at and above the modes
SEEDS = st.integers(0, 2**32 - 1)


# --- symmetry ---------------------------------------------------------------------------------------------


@PROPERTY
@given(layouts("mechanical"), st.floats(0.0, 2000.0))
def test_mass_stiffness_and_method_iii_matrices_are_symmetric(layout: Layout, omega_ref: float) -> None:
    """M, K(ω_ref), D(ω) (complex symmetric, not Hermitian) and Method III's M_e, C_e, K_e are symmetric,
    M_e, C_e, K_e positive semi-definite, and Method III condensed at s = jω gives back D(ω) − ω²M."""
    system = build(layout)
    m = mass_matrix(system)
    k = stiffness_matrix(system, omega_ref)
    d = dynamic_stiffness_matrix(system, OMEGA)
    # M: exactly symmetric (the tensor is copied into a symmetric block); positive definite by construction.
    np.testing.assert_array_equal(m, m.T)
    assert np.linalg.eigvalsh(m).min() > 0
    # K, D: Σ k t tᵀ summed in floating point; 1e-13 of the largest entry is rounding.
    np.testing.assert_allclose(k, k.T, rtol=0, atol=1e-13 * np.abs(k).max())
    np.testing.assert_allclose(d, np.swapaxes(d, 1, 2), rtol=0, atol=1e-13 * np.abs(d).max())
    ext = extended_system(system, "mechanical")
    nb = ext.n_body
    for name in ("mass", "damping", "stiffness"):
        x = getattr(ext, name)
        scale = max(np.abs(x).max(), 1e-300)
        np.testing.assert_allclose(x, x.T, rtol=0, atol=1e-13 * scale, err_msg=name)
        # PSD: a sum of element contributions that are each PSD; rounding allowance 1e-10 of the largest.
        assert np.linalg.eigvalsh(0.5 * (x + x.T)).min() >= -1e-10 * scale, name
    # Without massless nodes (Maxwell) the state-space pencil of Eq. 30 is symmetric as well.
    if ext.n_first_order == 0:
        np.testing.assert_allclose(ext.A, ext.A.T, rtol=0, atol=1e-13 * np.abs(ext.A).max())
        np.testing.assert_allclose(ext.B, ext.B.T, rtol=0, atol=1e-13 * np.abs(ext.B).max())
    # Dynamic condensation of the internal dofs: Z(s) = K + sC + s²M, Z_bb − Z_bi Z_ii⁻¹ Z_ib = D(ω) − ω² M
    # for the heavy coordinates; massless (Maxwell) nodes sit in the first-order block, so condense the
    # full second-order system built from the mechanical models instead.
    models = [element.mechanical_model() for _, _, element in system.elements()]
    vectors = np.vstack([mt.axis_vectors for mt in system.mounts])
    for i, w in enumerate(OMEGA):
        s = 1j * w
        total = -(w**2) * m + 0j
        for t, model in zip(vectors, models, strict=True):
            assert model is not None
            z = model.stiffness + s * model.damping + s**2 * model.mass
            k_axis = z[0, 0] - z[0, 1:] @ np.linalg.solve(z[1:, 1:], z[1:, 0]) if z.shape[0] > 1 else z[0, 0]
            total = total + k_axis * np.outer(t, t)
        z_full = ext.stiffness + s * ext.damping + s**2 * ext.mass
        if ext.n_first_order == 0:
            cond = z_full[:nb, :nb] - z_full[:nb, nb:] @ np.linalg.solve(z_full[nb:, nb:], z_full[nb:, :nb])
            # Two eliminations of the same internal dofs: agreement to 1e-9 of the largest entry.
            np.testing.assert_allclose(cond, total, rtol=0, atol=1e-9 * np.abs(total).max())
        np.testing.assert_allclose(
            d[i] - w**2 * m, total, rtol=0, atol=1e-9 * np.abs(total).max(), err_msg="Method III vs I"
        )


# --- reciprocity -------------------------------------------------------------------------------------------


@PROPERTY
@given(layouts("direct"))
def test_method_i_compliance_is_symmetric(layout: Layout) -> None:
    """Maxwell-Betti for every element law: H_ij(ω), the response of dof i to a unit load on dof j, built
    by exciting each dof in turn with mountlab.frf, equals H_ji."""
    system = build(layout)
    f_hz = OMEGA / (2 * np.pi)
    columns = [
        mountlab.frf(dataclasses.replace(system, excitation=unit_load(j)), f_hz, method="direct").response
        for j in range(6)
    ]
    h = np.stack(columns, axis=-1)  # (n_f, 6 response, 6 load)
    scale = np.abs(h).max(axis=(1, 2))[:, None, None]
    # Six solves of the same symmetric D(ω) with different right-hand sides: rounding amplified by the
    # condition of D (≤ ~1e5 here, near lightly damped resonances): 1e-9 of the largest entry.
    assert np.all(np.abs(h - np.swapaxes(h, 1, 2)) <= 1e-9 * scale), np.abs(h - np.swapaxes(h, 1, 2)).max()
    # And H is the inverse of the dynamic stiffness, solved independently here.
    z = dynamic_stiffness_matrix(system, OMEGA) - OMEGA[:, None, None] ** 2 * mass_matrix(system)
    assert np.all(np.abs(h - np.linalg.inv(z)) <= 1e-9 * scale)


# --- passivity ---------------------------------------------------------------------------------------------


@PROPERTY
@given(layouts("direct"), SEEDS)
def test_input_power_of_a_passive_system_is_not_negative(layout: Layout, seed: int) -> None:
    """For passive elements (Im K(jω) ≥ 0) the mean input power ½ Re(f^H jω q) is ≥ 0 at every ω, and
    equals the power dissipated in the mounts, ½ ω q^H Im D(ω) q (Im D symmetric PSD)."""
    system = build(layout)
    omega = np.sort(np.concatenate([OMEGA, 2 * np.pi * np.geomspace(0.1, 1000.0, 14)]))
    for _, _, element in system.elements():
        assert is_passive(element, omega), element.describe()
    rng = np.random.default_rng(seed)
    load = Excitation(
        torque=rng.normal(size=3), force=100 * rng.normal(size=3), point=rng.uniform(-0.3, 0.3, 3)
    )
    excited = dataclasses.replace(system, excitation=load)
    q = mountlab.frf(excited, omega / (2 * np.pi), method="direct").response
    f = load.generalized
    power = 0.5 * np.real(np.conj(f) @ (1j * omega[:, None] * q).T)
    d_imag = dynamic_stiffness_matrix(system, omega).imag
    dissipated = 0.5 * omega * np.real(np.einsum("fa,fab,fb->f", np.conj(q), d_imag, q))
    scale = 0.5 * np.abs(f).max() * omega * np.abs(q).max(axis=1)  # |f| |v|: the reactive power's size
    # Rounding allowance 1e-10 of |f||v|: the real part is a difference of products of that size.
    assert np.all(power >= -1e-10 * scale), (power / scale).min()
    np.testing.assert_allclose(power, dissipated, rtol=0, atol=1e-9 * scale.max())


# --- kinetic-energy fractions -------------------------------------------------------------------------------


@PROPERTY
@given(layouts("tf"))
def test_ke_fractions_sum_to_100_percent(layout: Layout) -> None:
    """Every mode's KE fractions (real modes; complex modes from the right and from the adjoint vectors,
    Methods II and III) lie in [0, 1] for complex modes and sum to 1."""
    system = build(layout)
    real = mountlab.modes(system, method="real")
    # Σ_i φ_i (Mφ)_i = φᵀMφ = 1 for mass-normalised φ; with products of inertia a single real-mode
    # fraction can be negative, so only the sum is checked there. 1e-12: rounding.
    np.testing.assert_allclose(real.ke_fractions.sum(axis=1), 1.0, rtol=0, atol=1e-12)
    methods = ["tf"] + (["mechanical"] if all(k != "tf" for row in layout.kinds for k in row) else [])
    for method in methods:
        result = mountlab.modes(system, method=method)
        for fractions in (result.ke_fractions, result.ke_fractions_adjoint):
            np.testing.assert_allclose(fractions.sum(axis=1), 1.0, rtol=0, atol=1e-12, err_msg=method)
            assert fractions.min() >= 0.0 and fractions.max() <= 1.0 + 1e-12, method


# --- invariance ---------------------------------------------------------------------------------------------


@PROPERTY
@given(layouts("mechanical"), SEEDS)
def test_frequencies_are_invariant_under_a_rigid_rotation(layout: Layout, seed: int) -> None:
    """Rotate positions, mount axes and the inertia tensor by Q: real-mode frequencies and the complex
    eigenvalues of Method III do not change."""
    q = random_rotation(seed)
    base, turned = build(layout), build(layout, rotation=q)
    # rtol 1e-9: the rotation rounds every input once (O(eps)); eigenvalues move by O(eps κ) with
    # κ = cond(M⁻¹K) below ~1e4 for these layouts.
    np.testing.assert_allclose(
        mountlab.modes(turned, method="real").natural_frequencies_hz,
        mountlab.modes(base, method="real").natural_frequencies_hz,
        rtol=1e-9,
    )
    lam0 = mountlab.modes(base, method="mechanical").eigenvalues
    lam1 = mountlab.modes(turned, method="mechanical").eigenvalues
    np.testing.assert_allclose(lam1, lam0, rtol=1e-8, atol=0)  # non-normal pencil: one digit more slack


def to_yaml(
    layout: Layout, units: str, rotation: FloatArray | None = None, shift: FloatArray | None = None
) -> str:
    """The layout as a system file with explicit units on every quantity.

    ``units="m"``: m, N/m, N*s/m, kg*m^2, rad; ``units="mm"``: mm, N/mm, kN/m, N*s/mm, g, kg*mm^2, deg.
    With ``rotation`` Q and ``shift`` t the whole system is rotated by Q and the frame translated by t:
    positions Q r + t, the CG (``body.cg``) at t, axes Q R, inertia Q I Qᵀ.
    """
    q = np.eye(3) if rotation is None else rotation
    t = np.zeros(3) if shift is None else shift
    mm = units == "mm"
    length = (1e3, "mm") if mm else (1.0, "m")
    stiff = (1e-3, "N/mm") if mm else (1.0, "N/m")
    stiff_alt = (1e-3, "kN/m") if mm else (1.0, "N/m")
    damp = (1e-3, "N*s/mm") if mm else (1.0, "N*s/m")
    mass_unit = (1e3, "g") if mm else (1.0, "kg")
    inertia_unit = (1e6, "kg*mm^2") if mm else (1.0, "kg*m^2")

    def qty(value: float, unit: tuple[float, str]) -> str:
        return f"{value * unit[0]!r} {unit[1]}"

    def vec(values: FloatArray, unit: tuple[float, str]) -> str:
        return "[" + ", ".join(qty(float(v), unit) for v in values) + "]"

    inertia = q @ layout.inertia @ q.T
    pairs = {"xx": (0, 0), "yy": (1, 1), "zz": (2, 2), "xy": (0, 1), "xz": (0, 2), "yz": (1, 2)}
    lines = [
        "name: random layout",
        "body:",
        f"  mass: {qty(layout.mass, mass_unit)}",
        "  inertia: {"
        + ", ".join(f"{k}: {qty(float(inertia[ij]), inertia_unit)}" for k, ij in pairs.items())
        + "}",
    ]
    if shift is not None:
        lines.append(f"  cg: {vec(t, length)}")
    lines.append("mounts:")
    for i in range(len(layout.positions)):
        angles = orientation_angles(q @ rotation_xyz(layout.angles[i]))
        shown = np.rad2deg(angles) if mm else angles
        angle_unit = "deg" if mm else "rad"
        lines += [
            f"  - name: m{i}",
            f"    position: {vec(q @ layout.positions[i] + t, length)}",
            "    orientation: [" + ", ".join(f"{float(a)!r} {angle_unit}" for a in shown) + "]",
        ]
        for a, axis in enumerate("uvw"):
            p = layout.values[i][a]
            if layout.kinds[i][a] == "kv":
                lines.append(f"    {axis}: {{k: {qty(p['k'], stiff)}, c: {qty(p['c'], damp)}}}")
            else:
                lines.append(
                    f"    {axis}: {{hydraulic: {{k_r: {qty(p['k'], stiff)}, c_r: {qty(p['c'], damp)}, "
                    f"m_M: {qty(p['m_M'], mass_unit)}, c_M: {qty(p['c_M'], damp)}, "
                    f"k_M: {qty(p['k_M'], stiff_alt)}}}}}"
                )
    return "\n".join(lines) + "\n"


def frequencies(system: System) -> tuple[FloatArray, ComplexArray]:
    return (
        mountlab.modes(system, method="real").natural_frequencies_hz,
        mountlab.modes(system, method="mechanical").eigenvalues,
    )


@PROPERTY
@given(layouts("file", max_mounts=3), SEEDS)
def test_file_frequencies_are_invariant_under_rotation_translation_and_units(
    layout: Layout, seed: int
) -> None:
    """Two invariants, 400 examples each, sharing their files (a load costs ~20 ms):

    * rotation and translation: the file whose frame is rotated by Q and translated by t (positions
      Q r + t, ``cg: t``, axes Q R, inertia Q I Qᵀ) has the modes of the system built in the CG frame from
      the model objects;
    * units: the same file written in m, N/m, kg, kg*m^2, rad and in mm, N/mm, kN/m, N*s/mm, g,
      kg*mm^2, deg gives the same modes.
    """
    q, t = random_rotation(seed), np.random.default_rng(seed).uniform(-2.0, 2.0, size=3)
    f_ref, lam_ref = frequencies(build(layout))
    f_m, lam_m = frequencies(mountlab.loads(to_yaml(layout, "m", rotation=q, shift=t)))
    f_mm, lam_mm = frequencies(mountlab.loads(to_yaml(layout, "mm", rotation=q, shift=t)))
    # Rotation and translation. rtol 1e-9 (real) and 1e-8 (complex, a non-normal pencil): the rotation
    # rounds every input once (O(eps)), r + t − t loses the digits of |t|/|r| (≤ ~10^2), the angles go
    # through repr and back; eigenvalues move by that times κ = cond(M⁻¹K), below ~1e4 here.
    np.testing.assert_allclose(f_m, f_ref, rtol=1e-9)
    np.testing.assert_allclose(lam_m, lam_ref, rtol=1e-8, atol=0)
    # Units: each mm-file value is the SI value times 10^k rounded once and converted back by pint (a few
    # ulp), amplified by κ as above.
    np.testing.assert_allclose(f_mm, f_m, rtol=1e-9)
    np.testing.assert_allclose(lam_mm, lam_m, rtol=1e-8, atol=0)


# --- biorthonormality --------------------------------------------------------------------------------------


@PROPERTY
@given(layouts("tf-paper"), layouts("tf"))
def test_biorthonormality_residuals_are_below_1e_10(paper_layout: Layout, layout: Layout) -> None:
    """Vᵀ A U = I and Vᵀ B U = −Λ to 1e-10 (LAPACK-style scaling) for Methods III, II and II-paper, both as
    reported by the eigensolution behind mountlab.modes and recomputed here from the pencil and the
    eigenvectors."""
    cases = [(build(layout), "tf"), (build(paper_layout), "tf-paper")]
    if all(k != "tf" for row in layout.kinds for k in row):
        cases.append((build(layout), "mechanical"))
    for system, method in cases:
        ext = extended_system(system, method)
        sol = eigensolution(ext)  # what mountlab.modes reports its residuals from
        assert sol.biorthonormality < 1e-10, (method, sol.biorthonormality)
        assert sol.biorthonormality_b < 1e-10, (method, sol.biorthonormality_b)
        u, v, a, b = sol.right, sol.left, ext.A, ext.B
        scale = np.outer(np.linalg.norm(v, axis=0), np.linalg.norm(u, axis=0))
        bio_a = np.abs(v.T @ a @ u - np.eye(u.shape[1])) / (np.linalg.norm(a, 2) * scale)
        bio_b = np.abs(v.T @ b @ u + np.diag(sol.eigenvalues)) / (np.linalg.norm(b, 2) * scale)
        assert bio_a.max() < 1e-10, (method, bio_a.max())
        assert bio_b.max() < 1e-10, (method, bio_b.max())
        # The vectors are eigenvectors: relative residuals of the right and adjoint problems (Eq. 31).
        lam = sol.eigenvalues
        res = np.linalg.norm(a @ u * lam + b @ u, axis=0) / (
            (np.abs(lam) * np.linalg.norm(a, 2) + np.linalg.norm(b, 2)) * np.linalg.norm(u, axis=0)
        )
        assert res.max() < 1e-10, (method, res.max())
