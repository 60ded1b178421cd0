"""Tier 3: invariants and consistency on random layouts.

Layouts come from hypothesis (derandomised, so CI sees the same examples every run) drawing a seed for
``np.random.default_rng``. The expected values are either an independent re-derivation (K assembled here
from paper notes, items 2-3, with the cross product written out) or a symmetry of the physics (rigid
rotation, change of units, change of reference frame, reciprocity, Newton's second law).
"""

from __future__ import annotations

import dataclasses

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

import mountlab
from mountlab.assembly import dynamic_stiffness_matrix, mass_matrix, stiffness_matrix
from mountlab.model import (
    Body,
    Excitation,
    Hydraulic,
    Hysteretic,
    KelvinVoigt,
    Mount,
    System,
    Table,
    rotation_xyz,
)

FloatArray = NDArray[np.float64]

# derandomize: the same examples on every run (STYLE.md, Tests); deadline off: the yaml loader and pint
# make the first example of a session slow.
SETTINGS = settings(derandomize=True, max_examples=25, deadline=None)
SEEDS = st.integers(min_value=0, max_value=2**32 - 1)


@dataclasses.dataclass(frozen=True)
class Layout:
    """Raw SI inputs of a random mounting system."""

    mass: float
    inertia: FloatArray
    positions: FloatArray  # (n, 3) m, relative to the CG
    angles: FloatArray  # (n, 3) rad, R = Rz Ry Rx
    k: FloatArray  # (n, 3) N/m on u, v, w
    c: FloatArray  # (n, 3) N s/m
    torque: FloatArray
    force: FloatArray
    point: FloatArray


def random_inertia(rng: np.random.Generator) -> FloatArray:
    """Q diag(p) Qᵀ with principal moments in [1, 2] kg m^2 (so the triangle inequality holds)."""
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return q @ np.diag(rng.uniform(1.0, 2.0, size=3)) @ q.T


def random_layout(seed: int, *, diagonal_inertia: bool = False) -> Layout:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 7))
    inertia = np.diag(rng.uniform(1.0, 2.0, size=3)) if diagonal_inertia else random_inertia(rng)
    return Layout(
        mass=float(rng.uniform(50.0, 200.0)),
        inertia=inertia,
        positions=rng.uniform(-0.4, 0.4, size=(n, 3)),
        angles=rng.uniform(-np.pi, np.pi, size=(n, 3)),
        k=rng.uniform(5e4, 5e5, size=(n, 3)),
        c=rng.uniform(10.0, 300.0, size=(n, 3)),
        torque=rng.normal(size=3),
        force=rng.normal(size=3) * 100.0,
        point=rng.uniform(-0.3, 0.3, size=3),
    )


def build(layout: Layout, rotation: FloatArray | None = None) -> System:
    """The layout as a System; with ``rotation`` Q, the whole system rigidly rotated by Q."""
    q = np.eye(3) if rotation is None else rotation
    mounts = tuple(
        Mount(
            name=f"m{i}",
            position=q @ layout.positions[i],
            rotation=q @ rotation_xyz(layout.angles[i]),
            elements=tuple(
                KelvinVoigt(float(k), float(c)) for k, c in zip(layout.k[i], layout.c[i], strict=True)
            ),
        )
        for i in range(len(layout.positions))
    )
    return System(
        body=Body(layout.mass, q @ layout.inertia @ q.T),
        mounts=mounts,
        excitation=Excitation(torque=q @ layout.torque, force=q @ layout.force, point=q @ layout.point),
    )


def independent_stiffness(layout: Layout) -> FloatArray:
    """K = Σ Tᵀ R diag(k) Rᵀ T, T = [I, L], L θ = θ × r (paper notes, items 2-3), built column by column."""
    k_total = np.zeros((6, 6))
    for r, angles, k in zip(layout.positions, layout.angles, layout.k, strict=True):
        ell = np.column_stack([np.cross(e, r) for e in np.eye(3)])
        t = np.hstack([np.eye(3), ell])
        rot = rotation_xyz(angles)
        k_total += t.T @ rot @ np.diag(k) @ rot.T @ t
    return k_total


def random_rotation(seed: int) -> FloatArray:
    q, r = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


@SETTINGS
@given(SEEDS)
def test_stiffness_matrix_matches_independent_assembly_and_is_psd(seed: int) -> None:
    layout = random_layout(seed)
    k = stiffness_matrix(build(layout))
    expected = independent_stiffness(layout)
    scale = np.abs(expected).max()
    # atol 1e-12 of the largest entry: two summation orders of the same products, rounding only.
    np.testing.assert_allclose(k, expected, rtol=0, atol=1e-12 * scale)
    np.testing.assert_array_equal(k, k.T)
    # PSD: a sum of k t tᵀ with k > 0; eigenvalues may dip below 0 only by rounding (1e-12 of the largest).
    assert np.linalg.eigvalsh(k).min() >= -1e-12 * scale


@SETTINGS
@given(SEEDS)
def test_dynamic_stiffness_is_complex_symmetric_with_psd_parts(seed: int) -> None:
    layout = random_layout(seed)
    omega = np.array([0.0, 3.0, 70.0, 600.0])
    d = dynamic_stiffness_matrix(build(layout), omega)
    scale = np.abs(d).max()
    # Method I's D(ω) is symmetric, not Hermitian (reciprocity); 1e-13 of the largest entry is rounding.
    np.testing.assert_allclose(d, np.swapaxes(d, 1, 2), rtol=0, atol=1e-13 * scale)
    k_ref = independent_stiffness(layout)
    c_ref = independent_stiffness(dataclasses.replace(layout, k=layout.c))  # C assembles like K (item 3)
    for i, w in enumerate(omega):
        np.testing.assert_allclose(d[i].real, k_ref, rtol=0, atol=1e-12 * np.abs(k_ref).max())
        np.testing.assert_allclose(
            d[i].imag, w * c_ref, rtol=0, atol=1e-12 * max(w * np.abs(c_ref).max(), 1e-300)
        )
        # Dissipation is non-negative: ω C is PSD (up to rounding).
        assert np.linalg.eigvalsh(0.5 * (d[i].imag + d[i].imag.T)).min() >= -1e-12 * scale


@SETTINGS
@given(SEEDS)
def test_ke_fractions_sum_to_one(seed: int) -> None:
    result = mountlab.modes(build(random_layout(seed)), method="real")
    # Σ_i φ_ir (Mφ_r)_i = φ_rᵀMφ_r exactly; 1e-12 allows rounding. (With products of inertia a single fraction
    # can be negative, so only the sum is checked here.)
    np.testing.assert_allclose(result.ke_fractions.sum(axis=1), 1.0, rtol=0, atol=1e-12)


@SETTINGS
@given(SEEDS)
def test_ke_fractions_are_fractions_for_a_diagonal_mass_matrix(seed: int) -> None:
    system = build(random_layout(seed, diagonal_inertia=True))
    result = mountlab.modes(system, method="real")
    # With diagonal M and mass-normalised φ, ξ_ir = M_ii φ_ir² ≥ 0 and each row sums to 1; 1e-12 for rounding.
    expected = (np.diag(mass_matrix(system))[:, None] * result.mode_shapes**2).T
    np.testing.assert_allclose(result.ke_fractions, expected, rtol=0, atol=1e-12)
    assert result.ke_fractions.min() >= -1e-12
    np.testing.assert_allclose(result.ke_fractions.sum(axis=1), 1.0, rtol=0, atol=1e-12)


@SETTINGS
@given(SEEDS, SEEDS)
def test_rigid_rotation_of_the_whole_system(seed: int, rotation_seed: int) -> None:
    """Rotate positions, mount axes, inertia and loads by Q: frequencies are unchanged and the response
    rotates with the system, q' = diag(Q, Q) q."""
    layout = random_layout(seed)
    q = random_rotation(rotation_seed)
    base, turned = build(layout), build(layout, rotation=q)
    f0 = mountlab.modes(base, method="real").natural_frequencies_hz
    f1 = mountlab.modes(turned, method="real").natural_frequencies_hz
    # rtol 1e-9: the eigenvalues of a symmetric-definite pencil move by O(eps κ) under the O(eps) rounding the
    # rotation introduces; κ = cond(M⁻¹K) stays below ~1e4 for these layouts.
    np.testing.assert_allclose(f1, f0, rtol=1e-9)
    f_hz = np.linspace(1.0, 60.0, 50)
    r0, r1 = mountlab.frf(base, f_hz), mountlab.frf(turned, f_hz)
    big_q = np.kron(np.eye(2), q)
    expected = r0.response @ big_q.T
    # rtol 1e-8 relative to the peak: the solve near lightly damped resonances amplifies rounding by 1/(2ζ).
    np.testing.assert_allclose(r1.response, expected, rtol=0, atol=1e-8 * np.abs(expected).max())


def to_yaml(layout: Layout, units: str, cg: FloatArray | None = None) -> str:
    """The layout as a system file, in SI (``units='m'``) or in mm-based units (``units='mm'``)."""
    shift = np.zeros(3) if cg is None else cg
    if units == "m":
        length, stiff, damp, inertia_unit, angle = (
            (1.0, "m"),
            (1.0, "N/m"),
            (1.0, "N*s/m"),
            (1.0, "kg*m^2"),
            "rad",
        )
    else:
        length, stiff, damp, inertia_unit, angle = (
            (1e3, "mm"),
            (1e-3, "N/mm"),
            (1e-3, "N*s/mm"),
            (1e6, "kg*mm^2"),
            "deg",
        )

    def q(value: float, unit: tuple[float, str]) -> str:
        return f"{value * unit[0]!r} {unit[1]}"

    def vec(values: FloatArray, unit: tuple[float, str]) -> str:
        return "[" + ", ".join(q(float(v), unit) for v in values) + "]"

    def ang(values: FloatArray) -> str:
        shown = values if angle == "rad" else np.rad2deg(values)
        return "[" + ", ".join(f"{float(v)!r} {angle}" for v in shown) + "]"

    inertia = layout.inertia
    lines = [
        "name: random layout",
        "body:",
        f"  mass: {layout.mass!r} kg",
        "  inertia: {"
        + ", ".join(
            f"{key}: {q(float(inertia[i, j]), inertia_unit)}"
            for key, (i, j) in {
                "xx": (0, 0),
                "yy": (1, 1),
                "zz": (2, 2),
                "xy": (0, 1),
                "xz": (0, 2),
                "yz": (1, 2),
            }.items()
        )
        + "}",
    ]
    if cg is not None:
        lines.append(f"  cg: {vec(shift, length)}")
    lines += [
        "excitation:",
        "  torque: [" + ", ".join(f"{float(v)!r} N*m" for v in layout.torque) + "]",
        "  force: [" + ", ".join(f"{float(v)!r} N" for v in layout.force) + "]",
        f"  point: {vec(layout.point + shift, length)}",
        "mounts:",
    ]
    for i, (r, a, k, c) in enumerate(zip(layout.positions, layout.angles, layout.k, layout.c, strict=True)):
        lines += [f"  - name: m{i}", f"    position: {vec(r + shift, length)}", f"    orientation: {ang(a)}"]
        for j, axis in enumerate("uvw"):
            lines.append(f"    {axis}: {{k: {q(float(k[j]), stiff)}, c: {q(float(c[j]), damp)}}}")
    return "\n".join(lines) + "\n"


@settings(derandomize=True, max_examples=10, deadline=None)
@given(SEEDS)
def test_mm_and_m_files_give_the_same_system(seed: int) -> None:
    layout = random_layout(seed)
    in_m = mountlab.loads(to_yaml(layout, "m"))
    in_mm = mountlab.loads(to_yaml(layout, "mm"))
    # rtol 1e-9: each mm value is the m value times 10^k rounded once and converted back by pint (a few ulp),
    # amplified by the eigenvalue condition as in the rotation test.
    np.testing.assert_allclose(
        mountlab.modes(in_mm, method="real").natural_frequencies_hz,
        mountlab.modes(in_m, method="real").natural_frequencies_hz,
        rtol=1e-9,
    )
    # The file in m must also be the layout itself (bare-SI and unit strings agree with the model classes).
    np.testing.assert_allclose(
        mountlab.modes(in_m, method="real").natural_frequencies_hz,
        mountlab.modes(build(layout), method="real").natural_frequencies_hz,
        rtol=1e-9,
    )
    f_hz = np.linspace(1.0, 60.0, 30)
    r_m, r_mm = mountlab.frf(in_m, f_hz).response, mountlab.frf(in_mm, f_hz).response
    # atol 1e-8 of the peak: as in the rotation test.
    np.testing.assert_allclose(r_mm, r_m, rtol=0, atol=1e-8 * np.abs(r_m).max())


@settings(derandomize=True, max_examples=10, deadline=None)
@given(SEEDS)
def test_cg_given_in_another_frame_gives_the_same_system(seed: int) -> None:
    """Positions in a frame where the CG sits at ``cg`` (and ``body.cg`` given) = CG-relative positions."""
    layout = random_layout(seed)
    cg = np.random.default_rng(seed + 1).uniform(-1.0, 1.0, size=3)
    relative = mountlab.loads(to_yaml(layout, "mm"))
    shifted = mountlab.loads(to_yaml(layout, "mm", cg=cg))
    # rtol 1e-9: positions r + cg and back lose digits in proportion to |cg|/|r| (≤ ~10 here), times κ.
    np.testing.assert_allclose(
        mountlab.modes(shifted, method="real").natural_frequencies_hz,
        mountlab.modes(relative, method="real").natural_frequencies_hz,
        rtol=1e-9,
    )
    f_hz = np.linspace(1.0, 60.0, 30)
    r0, r1 = mountlab.frf(relative, f_hz).response, mountlab.frf(shifted, f_hz).response
    # The excitation point is shifted with the mounts, so the load about the CG, hence q, is unchanged.
    np.testing.assert_allclose(r1, r0, rtol=0, atol=1e-8 * np.abs(r0).max())


def mixed_layout_system(layout: Layout) -> System:
    """The layout with a frequency-dependent element of every kind on some axes (all reciprocal)."""
    f_table = np.array([0.5, 5.0, 20.0, 50.0, 200.0])
    mounts = []
    for i, m in enumerate(build(layout).mounts):
        elements = list(m.elements)
        k = float(layout.k[i, 0])
        if i == 0:
            elements[2] = Hydraulic(k_r=k, c_r=198.0, m_M=62.8, c_M=2666.0, k_M=0.8 * k)
        elif i == 1:
            elements[0] = Hysteretic(k, 0.15)
        elif i == 2:
            elements[1] = Table(
                f_table, k * np.array([1.0, 1.1, 1.3, 1.6, 2.0]), np.array([90.0, 70.0, 50, 40, 30])
            )
        mounts.append(dataclasses.replace(m, elements=tuple(elements)))
    return dataclasses.replace(build(layout), mounts=tuple(mounts))


@SETTINGS
@given(SEEDS)
def test_method_i_reciprocity(seed: int) -> None:
    """Maxwell-Betti: the displacement at B along e_b for a unit force at A along e_a equals the
    displacement at A along e_a for a unit force at B along e_b (D(ω) is symmetric for every element law)."""
    layout = random_layout(seed)
    system = mixed_layout_system(layout)
    rng = np.random.default_rng(seed + 7)
    point_a, point_b = rng.uniform(-0.4, 0.4, size=(2, 3))
    e_a, e_b = (v / np.linalg.norm(v) for v in rng.normal(size=(2, 3)))
    f_hz = np.geomspace(0.5, 150.0, 120)

    def transfer(at: FloatArray, along: FloatArray, to: FloatArray, read: FloatArray) -> np.ndarray:
        excited = dataclasses.replace(system, excitation=Excitation(force=along, point=at))
        result = mountlab.frf(excited, f_hz, points={"p": to})
        return result.point_displacement[:, 0, :] @ read

    h_ba = transfer(point_a, e_a, point_b, e_b)
    h_ab = transfer(point_b, e_b, point_a, e_a)
    # rtol 1e-9 of the peak per sweep: both come from the same symmetric D(ω), different right-hand sides;
    # rounding near lightly damped peaks is amplified by ~1/(2ζ) ≤ 1e3.
    np.testing.assert_allclose(h_ab, h_ba, rtol=0, atol=1e-9 * np.abs(h_ba).max())


@SETTINGS
@given(SEEDS)
def test_mount_forces_balance_applied_and_inertial_loads(seed: int) -> None:
    """Newton for the body: Σ_i [f_i; r_i × f_i] = g + ω² M q, with f_i the force mount i passes to the base
    and g = [F; T + p × F]."""
    layout = random_layout(seed)
    system = mixed_layout_system(layout)
    f_hz = np.geomspace(0.5, 150.0, 80)
    result = mountlab.frf(system, f_hz)
    w2 = (2 * np.pi * f_hz) ** 2
    positions = np.array([m.position for m in system.mounts])
    total_force = result.mount_force.sum(axis=1)
    total_moment = np.cross(positions[None, :, :], result.mount_force).sum(axis=1)
    g = np.concatenate([layout.force, layout.torque + np.cross(layout.point, layout.force)])
    inertial = w2[:, None] * (result.response @ mass_matrix(system).T)
    expected = g[None, :] + inertial
    error = np.abs(np.hstack([total_force, total_moment]) - expected).max(axis=1)
    scale = np.abs(expected).max(axis=1)
    # 1e-9 of each frequency's largest load: the forces are k·(t·q) summed over ~15 elements with |k t q|
    # up to ~1e3 times the net near resonance, so rounding is ~1e-13 relative, far below 1e-9.
    assert np.all(error <= 1e-9 * scale), float((error / scale).max())


@SETTINGS
@given(SEEDS)
def test_mount_forces_tend_to_static_equilibrium(seed: int) -> None:
    layout = random_layout(seed)
    system = build(layout)
    g = np.concatenate([layout.force, layout.torque + np.cross(layout.point, layout.force)])
    # At 1e-4 Hz the inertial term ω² M q is ~4e-7 times the static load (ω² / ω_n² with ω_n ≥ 2π·3 Hz),
    # so 1e-6 of the load bounds it.
    result = mountlab.frf(system, np.array([1e-4]))
    positions = np.array([m.position for m in system.mounts])
    forces = result.mount_force[0]
    total = np.concatenate([forces.sum(axis=0), np.cross(positions, forces).sum(axis=0)])
    np.testing.assert_allclose(total.real, g, rtol=0, atol=1e-6 * np.abs(g).max())
    # The static analysis satisfies the same equilibrium exactly (rounding: 1e-10 of the load).
    stat = mountlab.static(system)
    total_static = np.concatenate(
        [stat.force_global.sum(axis=0), np.cross(positions, stat.force_global).sum(axis=0)]
    )
    np.testing.assert_allclose(total_static, g, rtol=0, atol=1e-10 * np.abs(g).max())
