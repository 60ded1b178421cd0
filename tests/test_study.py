"""Studies: batched kernels against one ``mountlab.modes`` run per variant, sampling, statistics."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

import mountlab
from mountlab.design._sampling import saltelli_rows, sample_values
from mountlab.design._statistics import summarize, wilson_interval
from mountlab.design._study import study
from mountlab.io.study_file import loads_study
from mountlab.model.body import Body
from mountlab.model.study_spec import Requirement, Sampler
from mountlab.model.system import DOF_NAMES

HYDRAULIC = "park_singh_sec52_hydraulic.yaml"

GRID = """
system: {system}
method: {method}
sampler: {{kind: grid, levels: 3}}
parameters:
  - {{field: "mounts[0].w", kind: scale, distribution: uniform, low: 0.8, high: 1.2}}
  - {{field: "mounts[2].position.z", kind: offset, distribution: uniform, low: -20 mm, high: 20 mm}}
  - {{field: "body.mass", kind: scale, distribution: normal, sigma: 0.05}}
outputs: {outputs}
"""


def _variant(system: mountlab.System, w_scale: float, dz: float, mass_scale: float) -> mountlab.System:
    """The variant built by hand, independently of the study's own variant code."""
    mounts = list(system.mounts)
    m0 = mounts[0]
    mounts[0] = dataclasses.replace(
        m0, elements=(m0.elements[0], m0.elements[1], m0.elements[2].scaled(w_scale))
    )
    m2 = mounts[2]
    mounts[2] = dataclasses.replace(m2, position=m2.position + np.array([0.0, 0.0, dz]))
    body = Body(mass=system.body.mass * mass_scale, inertia=system.body.inertia)
    return dataclasses.replace(system, body=body, mounts=tuple(mounts))


def _match(mass: np.ndarray, nominal: np.ndarray, shapes: np.ndarray, usable: np.ndarray) -> np.ndarray:
    """For each nominal mode, the variant mode with the largest mass-weighted MAC (a plain loop)."""
    out = []
    for t in range(nominal.shape[1]):
        best, best_mac = -1, -1.0
        for r in range(shapes.shape[1]):
            if not usable[r]:
                continue
            a, b = nominal[:, t], shapes[:, r]
            mac = abs(np.vdot(a, mass @ b)) ** 2 / (np.vdot(a, mass @ a).real * np.vdot(b, mass @ b).real)
            if mac > best_mac:
                best, best_mac = r, mac
        out.append(best)
    return np.array(out)


@pytest.mark.parametrize("method", ["mechanical", "tf", "real"])
def test_grid_of_27_equals_27_modes_runs(examples_dir: Path, method: str) -> None:
    # mechanical and real use the stacked assembly, tf the per-variant one; all must equal mountlab.modes.
    peaks = "" if method == "real" else ", {frf_peak: {dof: rx, band: [5 Hz, 60 Hz], points: 100}}"
    text = GRID.format(system=HYDRAULIC, method=method, outputs=f"[modes, roll_purity{peaks}]")
    spec = loads_study(text, file="grid.yaml", folder=examples_dir)
    from mountlab.design._batched import assembly_plan

    assert assembly_plan(spec.system, method, spec.parameters).stacked  # the array assembly is tested
    result = study(spec, chunk=10)  # three chunks of 10, 10 and 7 variants
    table = result.variants
    assert len(table) == 27
    system = spec.system
    # Independent grid: 3 levels from low to high (normal: mean ± 2 sigma), last parameter fastest.
    levels = [np.linspace(0.8, 1.2, 3), np.linspace(-0.02, 0.02, 3), np.linspace(0.9, 1.1, 3)]
    grid = np.array([(a, b, c) for a in levels[0] for b in levels[1] for c in levels[2]])
    np.testing.assert_allclose(
        table[["mounts[0].w", "mounts[2].position.z", "body.mass"]].to_numpy(), grid, rtol=1e-15, atol=1e-18
    )
    nominal = mountlab.modes(system, method)
    keep = [
        r
        for r in range(nominal.natural_frequencies_hz.size)
        if getattr(nominal, "kinds", ("body",) * 6)[r] != "overdamped"
    ]
    mass0 = system.body.mass_matrix
    assert not table["tracking_ambiguous"].any()
    for i, (ws, dz, ms) in enumerate(grid):
        variant = _variant(system, ws, dz, ms)
        ref = mountlab.modes(variant, method)
        if method == "real":
            usable = np.ones(ref.natural_frequencies_hz.size, dtype=bool)
        else:
            usable = np.array([k != "overdamped" for k in ref.kinds]) | True
        match = _match(
            mass0, nominal.mode_shapes[:, keep].astype(complex), ref.mode_shapes.astype(complex), usable
        )
        for t, name in enumerate(result.mode_names):
            r = match[t]
            dof = int(np.argmax(nominal.ke_fractions[keep[t]]))
            # 1e-9 relative: the bound; both solve the same eigenproblem with LAPACK (round-off
            # is about 1e-13 here), assembled in different orders.
            assert table[f"mode[{name}].frequency_hz"][i] == pytest.approx(
                ref.natural_frequencies_hz[r], rel=1e-9
            )
            assert table[f"mode[{name}].damping_ratio"][i] == pytest.approx(
                ref.damping_ratios[r], rel=1e-9, abs=1e-12
            )
            assert table[f"mode[{name}].ke_fraction"][i] == pytest.approx(
                ref.ke_fractions[r, dof], rel=1e-9, abs=1e-12
            )
        assert table["roll_purity"][i] == pytest.approx(mountlab.roll_purity(ref), rel=1e-9)
        if method != "real":
            f_peak = table["frf_peak[rx].frequency_hz"][i]
            h = mountlab.frf(variant, np.array([f_peak]), method="direct").response[0, DOF_NAMES.index("rx")]
            # Method I at the study's peak frequency: same value to 1e-9 (Method I = III, round-off).
            assert table["frf_peak[rx].magnitude"][i] == pytest.approx(abs(h), rel=1e-9)
            dense = np.geomspace(5, 60, 4000)
            top = np.abs(mountlab.frf(variant, dense, method="direct").response[:, 3]).max()
            # The refined peak is at least the dense grid's largest value (less round-off).
            assert table["frf_peak[rx].magnitude"][i] >= top * (1 - 1e-12)


@pytest.mark.parametrize("method", ["mechanical", "tf"])
def test_per_variant_path_equals_stacked_path(examples_dir: Path, method: str) -> None:
    # An orientation parameter forces the per-variant assembly; at its zero level (every
    # second row) the variants equal the stacked ones to round-off (1e-10: different assembly order and
    # the angles' round trip through the rotation matrix).
    base = GRID.format(system=HYDRAULIC, method=method, outputs="[modes, roll_purity]")
    spec = loads_study(base, file="a.yaml", folder=examples_dir)
    extra = base.replace(
        "outputs:",
        '  - {field: "mounts[1].orientation.x", kind: offset, distribution: uniform, low: 0 deg, high: 1 deg, '
        "levels: 2}\noutputs:",
    )
    spec2 = loads_study(extra, file="b.yaml", folder=examples_dir)
    a = study(spec).variants
    b = study(spec2).variants.iloc[::2].reset_index(drop=True)
    for name in a.columns:
        if name.endswith(("frequency_hz", "damping_ratio", "ke_fraction")) or name == "roll_purity":
            np.testing.assert_allclose(b[name], a[name], rtol=1e-10)


def test_samples_are_reproducible_and_bounded() -> None:
    from mountlab.model.study_spec import Parameter, Target

    p = Parameter("x", "scale", "normal", 1 - 6 * 0.1, 1 + 6 * 0.1, 1.0, 0.1, 3, 0.8, 1.2, (Target("mass"),))
    q = Parameter(
        "y", "offset", "uniform", -1.0, 1.0, 0.0, 2 / math.sqrt(12), 3, -1.0, 1.0, (Target("mass"),)
    )
    for kind, n in (("random", 500), ("lhs", 500), ("sobol", 512), ("halton", 500)):
        s = Sampler(kind, n, 3)  # type: ignore[arg-type]
        a, b = sample_values(s, (p, q)), sample_values(s, (p, q))
        assert np.array_equal(a, b) and a.shape == (n, 2)
        assert np.all((a[:, 0] >= p.low) & (a[:, 0] <= p.high)) and np.all(np.abs(a[:, 1]) <= 1)
        # mean of N(1, 0.1) within 5 standard errors (0.1/sqrt(n)); uniform on [-1, 1] likewise.
        assert abs(a[:, 0].mean() - 1.0) < 5 * 0.1 / math.sqrt(n)
        assert abs(a[:, 1].mean()) < 5 * 0.578 / math.sqrt(n)
    corners = sample_values(Sampler("corners", 0, 0), (p, q))
    np.testing.assert_allclose(corners, [[0.8, -1], [0.8, 1], [1.2, -1], [1.2, 1]])


def test_wilson_interval_closed_forms() -> None:
    # 0 of n: upper bound z²/(n + z²) (Wilson 1927, the score interval at p = 0).
    z2 = 1.959963984540054**2
    assert wilson_interval(0, 10) == pytest.approx((0.0, z2 / (10 + z2)), abs=1e-15)
    # 50 of 100: symmetric about 0.5, half-width z sqrt(0.25/n + z²/4n²) / (1 + z²/n).
    half = 1.959963984540054 * math.sqrt(0.25 / 100 + z2 / 40000) / (1 + z2 / 100)
    assert wilson_interval(50, 100) == pytest.approx((0.5 - half, 0.5 + half), rel=1e-12)


def test_sobol_indices_of_an_additive_function() -> None:
    # Y = 2 x1 + x2 with x uniform on [0, 1]: S1 = ST = 4/5 and 1/5 (variances 4/12 and 1/12).
    sampler = Sampler("saltelli", 4096, 5)
    u = saltelli_rows(sampler, 2)
    y = 2 * u[:, 0] + u[:, 1]
    cols = {"a": u[:, 0], "b": u[:, 1], "y": y, "tracking_ambiguous": np.zeros(y.size, dtype=bool)}
    req = Requirement("y", 1.0, math.inf, "y >= 1")
    summary = summarize(cols, ("a", "b"), ("y",), (req,), saltelli_base=4096, seed=1)
    assert summary.sensitivity_method == "sobol"
    s = {x.parameter: x for x in summary.sensitivities}
    # Saltelli/Jansen estimators with 4096 base samples: error about 1/sqrt(4096) ≈ 0.016; 0.05 allows 3σ.
    assert s["a"].first == pytest.approx(0.8, abs=0.05) and s["a"].total == pytest.approx(0.8, abs=0.05)
    assert s["b"].first == pytest.approx(0.2, abs=0.05) and s["b"].total == pytest.approx(0.2, abs=0.05)
    # P(2 x1 + x2 >= 1) = 1 - 1/4 (the triangle x2 < 1 - 2 x1 has area 1/4); 4 standard errors.
    r = summary.requirements[0]
    assert r.probability == pytest.approx(0.75, abs=4 * math.sqrt(0.75 * 0.25 / y.size))
    assert r.ci_low < r.probability < r.ci_high


def test_rank_correlations_without_saltelli(examples_dir: Path) -> None:
    text = GRID.format(system=HYDRAULIC, method="mechanical", outputs="[modes]")
    result = study(loads_study(text, file="g.yaml", folder=examples_dir))
    assert result.summary.sensitivity_method == "spearman"
    rho = {(s.output, s.parameter): s.first for s in result.summary.sensitivities}
    # A heavier body lowers the bounce frequency: a negative rank correlation.
    assert rho[("mode[z].frequency_hz", "body.mass")] < 0


def _square_system() -> mountlab.System:
    """Four identical isotropic mounts at the corners of a square under a body with Ixx = Iyy: the x and y
    modes (and rx, ry) have equal frequencies, a cluster of repeated eigenvalues."""
    element = mountlab.KelvinVoigt(k=2.0e5, c=40.0)
    mounts = tuple(
        mountlab.Mount(str(i), np.array([sx * 0.3, sy * 0.3, -0.1]), np.eye(3), (element, element, element))
        for i, (sx, sy) in enumerate([(1, 1), (-1, 1), (-1, -1), (1, -1)])
    )
    body = Body(mass=80.0, inertia=np.diag([2.0, 2.0, 3.0]))
    return mountlab.System(
        body=body, mounts=mounts, excitation=mountlab.Excitation(torque=np.array([1.0, 0, 0]))
    )


@pytest.mark.parametrize("which", ["hydraulic", "square"])
def test_adjoint_vectors_are_biorthonormal(examples_dir: Path, which: str) -> None:
    # Vᵀ A U = I and Vᵀ B U = −Λ for every variant (paper notes item 8), also for the repeated
    # eigenvalues of the square system, where the symmetric shortcut V ∝ U does not hold.
    from mountlab.design._batched import assemble, assembly_plan, solve
    from mountlab.model.study_spec import Parameter, Target

    system = mountlab.load(examples_dir / HYDRAULIC) if which == "hydraulic" else _square_system()
    p = Parameter("body.mass", "scale", "uniform", 0.9, 1.1, 1.0, 0.05, 3, 0.9, 1.1, (Target("mass"),))
    plan = assembly_plan(system, "mechanical", (p,))
    assert plan.stacked
    stack = assemble(plan, np.array([[0.9], [1.0], [1.1]]))
    sol = solve(plan, stack)
    assert sol.left is not None
    for i in range(3):
        u, v, a, b = sol.right[i], sol.left[i], stack.a[i], stack.b[i]
        # 1e-9 of ‖A‖: LAPACK-level round-off is 1e-13 here.
        np.testing.assert_allclose(v.T @ a @ u, np.eye(u.shape[0]), atol=1e-9 * np.linalg.norm(a, 2))
        np.testing.assert_allclose(
            v.T @ b @ u, -np.diag(sol.eigenvalues[i]), atol=1e-9 * np.linalg.norm(b, 2)
        )


def test_histogram_plot(examples_dir: Path) -> None:
    pytest.importorskip("matplotlib")
    from mountlab.plotting import plot_study_histogram

    text = GRID.format(system=HYDRAULIC, method="mechanical", outputs="[modes]")
    text += 'requirements:\n  - {output: "mode[rx].frequency", within: [20 Hz, 25 Hz]}\n'
    result = study(loads_study(text, file="g.yaml", folder=examples_dir))
    ax = plot_study_histogram(result, "mode[rx].frequency_hz")
    assert ax.get_xlabel() == "mode[rx].frequency_hz [Hz]"
    assert sum(bar.get_height() for bar in ax.containers[0]) == 27  # every variant in the histogram
    assert "P = " in ax.get_legend().get_texts()[0].get_text()
    with pytest.raises(ValueError, match="no column"):
        plot_study_histogram(result, "mode[qq].frequency_hz")


@pytest.mark.parametrize("method", ["mechanical", "tf", "real"])
def test_plane_model_with_kept_dofs(examples_dir: Path, tmp_path: Path, method: str) -> None:
    # A plane model (dofs: [y, z, rx]) and an inertia parameter through the stacked assembly: every
    # tracked frequency and the roll purity equal mountlab.modes of the variant (1e-9, as above).
    text = (examples_dir / HYDRAULIC).read_text()
    (tmp_path / "plane.yaml").write_text("dofs: [y, z, rx]\n" + text)
    study_text = f"""
system: plane.yaml
method: {method}
sampler: {{kind: random, samples: 12, seed: 2}}
parameters:
  - {{field: "mounts[0].w", kind: scale, distribution: uniform, low: 0.8, high: 1.2}}
  - {{field: "body.inertia.xx", kind: scale, distribution: uniform, low: 0.9, high: 1.1}}
outputs: [modes, roll_purity]
"""
    spec = loads_study(study_text, file="s.yaml", folder=tmp_path)
    result = study(spec)
    table = result.variants
    for i in range(12):
        w, ixx = table["mounts[0].w"][i], table["body.inertia.xx"][i]
        mounts = list(spec.system.mounts)
        m0 = mounts[0]
        mounts[0] = dataclasses.replace(m0, elements=(*m0.elements[:2], m0.elements[2].scaled(w)))
        inertia = spec.system.body.inertia.copy()
        inertia[0, 0] *= ixx
        variant = dataclasses.replace(
            spec.system, mounts=tuple(mounts), body=Body(mass=spec.system.body.mass, inertia=inertia)
        )
        ref = mountlab.modes(variant, method)
        got = np.sort([table[f"mode[{n}].frequency_hz"][i] for n in result.mode_names])
        np.testing.assert_allclose(got, np.sort(ref.natural_frequencies_hz), rtol=1e-9)
        assert table["roll_purity"][i] == pytest.approx(mountlab.roll_purity(ref), rel=1e-9)
