"""Fitting measured dynamic stiffness: data checks, Kramers-Kronig, vector fitting, mechanical models.

Tier 2 (known-answer recovery) mostly: synthetic K(jω) from a known element with 0.5 % complex noise,
K + 0.005 |K| (a + jb)/√2 with a, b standard normal (so |noise|/|K| has RMS 0.5 %), seeded.
"""

from __future__ import annotations

import re
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

from mountlab.errors import InputError
from mountlab.fitting import check_data, estimate_noise, fit, kramers_kronig, vector_fit
from mountlab.fitting._vectfit import PASSIVITY_F_MIN_HZ, PASSIVITY_SPAN, passivity_grid_hz
from mountlab.io.measured import MeasuredData, read_measured
from mountlab.io.system_file import loads
from mountlab.model import Hydraulic, Hysteretic, Maxwell, TransferFunction

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "measured_hydromount.csv"
# Paper Sec. 5.2 hydraulic mount (k_M in N/mm: paper notes, item 14).
PAPER_MOUNT = Hydraulic(k_r=512.95e3, c_r=198.0, m_M=62.8, c_M=2666.0, k_M=436.95e3)
# A rubber-like chain with relaxation frequencies 2 Hz and 15 Hz inside the band.
CHAIN = Maxwell(300e3, ((200e3, 200e3 / (2 * np.pi * 2.0)), (150e3, 150e3 / (2 * np.pi * 15.0))))
NOISE = 0.005


def band(lo: float = 0.5, hi: float = 50.0, n: int = 300) -> np.ndarray:
    return np.logspace(np.log10(lo), np.log10(hi), n)


def noisy(K: np.ndarray, seed: int, level: float = NOISE) -> np.ndarray:
    rng = np.random.default_rng(seed)
    eps = (rng.standard_normal(K.size) + 1j * rng.standard_normal(K.size)) / np.sqrt(2)
    return np.asarray(K + level * np.abs(K) * eps)


def measured(element: object, f: np.ndarray, seed: int | None = 0) -> MeasuredData:
    K = element.dynamic_stiffness(2 * np.pi * f)  # type: ignore[attr-defined]
    return MeasuredData(f, K if seed is None else noisy(K, seed), source="synthetic")


def min_im_ratio(element: TransferFunction | Hydraulic | Maxwell, f_max: float) -> float:
    """min Im K/|K| on a random dense log grid 0.01 Hz ... 10 f_max (independent of the fit's own grid)."""
    rng = np.random.default_rng(99)
    f = np.sort(10 ** rng.uniform(np.log10(PASSIVITY_F_MIN_HZ), np.log10(PASSIVITY_SPAN * f_max), 20000))
    K = element.dynamic_stiffness(2 * np.pi * f)
    return float(np.min(K.imag / np.abs(K)))


# ---------------------------------------------------------------- data checks and causality


def test_hysteretic_table_is_flagged_non_causal() -> None:
    # K = k(1 + jη) over 0.5-50 Hz predicts Re K rising by (2η/π) ln(100) k ≈ 29 % of k for η = 0.1.
    for eta in (0.05, 0.1, 0.2):
        data = measured(Hysteretic(300e3, eta), band(), seed=1)
        kk = kramers_kronig(data.f_hz, data.K)
        assert not kk.causal and kk.conclusive
        assert kk.residual > 1.4 * kk.threshold  # a clear verdict, not a near miss


@pytest.mark.parametrize("element", [PAPER_MOUNT, CHAIN], ids=["hydraulic", "maxwell"])
@pytest.mark.parametrize("seed", [None, 0, 1])
def test_causal_elements_pass_the_kramers_kronig_check(element: object, seed: int | None) -> None:
    data = measured(element, band(), seed)
    kk = kramers_kronig(data.f_hz, data.K)
    assert kk.causal
    # Exact data: only the piecewise-linear Im K and the tail power laws limit the transform (< 0.1 %);
    # noisy data: the residual is the noise of Re K, 0.5 %/√2 ≈ 0.35 %, well below the 2 % threshold.
    assert kk.residual < (1e-3 if seed is None else 0.006)


def test_kramers_kronig_on_a_narrow_band_is_marked_inconclusive() -> None:
    data = measured(Hysteretic(300e3, 0.1), band(10.0, 30.0, 100), seed=None)
    assert not kramers_kronig(data.f_hz, data.K).conclusive


def test_noise_estimate() -> None:
    f = band()
    for level in (0.002, 0.005, 0.02):
        data = measured(PAPER_MOUNT, f)
        K = noisy(PAPER_MOUNT.dynamic_stiffness(2 * np.pi * f), 3, level)
        # 296 samples of an exponential distribution: the median-based estimate is within ~15 %.
        assert estimate_noise(f, K) == pytest.approx(level, rel=0.15)
    assert estimate_noise(f, measured(PAPER_MOUNT, f, seed=None).K) < 1e-6  # smooth data: no "noise"
    del data


def test_check_data_reports_order_sign_and_loss_angle() -> None:
    f = band(1, 50, 40)
    K = CHAIN.dynamic_stiffness(2 * np.pi * f)
    f_bad = f.copy()
    f_bad[10] = f_bad[9]
    result = check_data(f_bad, K)
    assert [i.index for i in result.errors] == [10] and "repeats" in result.errors[0].message
    K_bad = K.copy()
    K_bad[5] = -K_bad[5].real + 1j * K_bad[5].imag  # negative storage stiffness: loss angle > 90°
    K_bad[7] = K_bad[7].real - 1j * abs(K_bad[7].imag)  # negative damping: loss angle < 0
    result = check_data(f, K_bad)
    assert not result.errors
    messages = {(i.index, i.field): i.message for i in result.warnings}
    assert "not positive" in messages[(5, "k")]
    assert "outside (0°, 90°)" in messages[(5, "c")]
    assert "negative damping" in messages[(7, "c")]


# ---------------------------------------------------------------- vector fitting


def known_tf() -> TransferFunction:
    """Hydraulic mount plus one Maxwell branch: a pair and a real pole, num order 4 over den order 3."""
    hyd = PAPER_MOUNT.transfer_function()
    branch = Maxwell(0.0, ((100e3, 100e3 / (2 * np.pi * 5.0)),)).transfer_function()
    num = np.polyadd(np.polymul(hyd.num, branch.den), np.polymul(branch.num, hyd.den))
    return TransferFunction.from_coefficients(num, np.polymul(hyd.den, branch.den))


@pytest.mark.parametrize(("element", "poles"), [(known_tf(), 3), (PAPER_MOUNT, 2)], ids=["tf", "hydraulic"])
def test_rational_fit_recovers_known_tf(element: TransferFunction | Hydraulic, poles: int) -> None:
    f = band()
    result = fit(measured(element, f, seed=4), "rational")
    assert result.order == poles  # chosen by BIC
    true = element.dynamic_stiffness(2 * np.pi * f)
    # 1 % in K(jω) over the band (against the exact K, not the noisy data): 0.5 % noise averaged over
    # 300 points leaves ~0.1 %.
    assert np.max(np.abs(result.K_fit - true) / np.abs(true)) < 0.01
    assert result.stable and np.all(result.poles.real < 0)
    assert np.sort_complex(result.poles) == pytest.approx(
        np.sort_complex(element.transfer_function().poles()), rel=0.01
    )
    assert result.passive and min_im_ratio(result.element, f.max()) >= 0
    assert result.rms_error == pytest.approx(NOISE, rel=0.15)  # the residual is the noise


def test_passivity_is_enforced_not_only_checked() -> None:
    # Rubber data whose Im K was pushed below zero at the lowest frequencies (a bad phase calibration):
    # the unconstrained fit follows it into Im K < 0; the enforced fit stays passive on the whole grid.
    f = band()
    K = CHAIN.dynamic_stiffness(2 * np.pi * f)
    K = noisy(K, 5) - 1j * 0.01 * np.abs(K)
    free = vector_fit(f, K, 3, enforce_passivity=False)
    assert free.passivity_margin < -1e-3
    forced = vector_fit(f, K, 3)
    assert forced.passivity_enforced and forced.passivity_margin >= 0
    num, den = forced.model.coefficients()
    tf = TransferFunction.from_coefficients(num, den)
    assert min_im_ratio(tf, f.max()) >= -1e-9
    # The constrained fit stays close to the data where the data are passive.
    top = f > 5
    assert np.max(np.abs(tf.dynamic_stiffness(2 * np.pi * f[top]) - K[top]) / np.abs(K[top])) < 0.03


def test_passivity_grid_spans_the_required_band() -> None:
    grid = passivity_grid_hz(50.0)
    assert grid[0] == pytest.approx(0.01) and grid[-1] == pytest.approx(500.0)
    assert np.all(np.diff(np.log10(grid)) <= 1 / 50 + 1e-12)


def test_rational_fit_of_given_order_and_terms() -> None:
    f = band()
    result = fit(measured(CHAIN, f, seed=6), "rational", order=2, terms="d")
    assert result.order == 2 and not result.criterion
    rational = result.element.transfer_function()
    assert rational.numerator_order == rational.denominator_order == 2  # d only: proper
    true = CHAIN.dynamic_stiffness(2 * np.pi * f)
    assert np.max(np.abs(result.K_fit - true) / np.abs(true)) < 0.01


def test_rational_fit_agrees_with_scikit_rf() -> None:
    skrf = pytest.importorskip("skrf")
    from skrf.vectorFitting import VectorFitting

    f = band()
    data = measured(PAPER_MOUNT, f, seed=7)
    ours = fit(data, "rational", order=2)
    net = skrf.Network(frequency=skrf.Frequency.from_f(f, unit="hz"), s=data.K.reshape(-1, 1, 1) / 1e6)
    vf = VectorFitting(net)
    with warnings.catch_warnings():  # scikit-rf's own warnings are not ours (filterwarnings=error)
        warnings.simplefilter("ignore")
        vf.vector_fit(
            n_poles_real=0, n_poles_cmplx=1, fit_constant=True, fit_proportional=True, enforce_dc=False
        )
    theirs = np.concatenate([vf.poles, np.conj(vf.poles)])
    # Same model class, same data: the poles agree to the noise-limited accuracy of either (~0.1 %).
    assert np.sort_complex(ours.poles) == pytest.approx(np.sort_complex(theirs), rel=5e-3)
    K_theirs = vf.get_model_response(0, 0, f) * 1e6
    assert np.max(np.abs(ours.K_fit - K_theirs) / np.abs(K_theirs)) < 5e-3


# ---------------------------------------------------------------- mechanical models


def hydraulic_parameters(element: Hydraulic) -> np.ndarray:
    return np.array([element.k_r, element.c_r, element.m_M, element.c_M, element.k_M])


def test_hydraulic_fit_recovers_the_paper_mount() -> None:
    # 0.5-100 Hz, 300 points: the reported standard errors are 0.03-0.11 % except c_r (0.5 %: c_r ω is
    # at most 12 % of |K| in the band), so 2 % in every parameter is more than 3.5 σ.
    result = fit(measured(PAPER_MOUNT, band(0.5, 100.0), seed=8), "hydraulic")
    assert isinstance(result.element, Hydraulic)
    got, true = hydraulic_parameters(result.element), hydraulic_parameters(PAPER_MOUNT)
    assert got == pytest.approx(true, rel=0.02)
    assert result.relative_std["c_r"] < 0.01
    assert result.passive and result.stable


def test_hydraulic_fit_reports_honest_standard_errors() -> None:
    # Over 1-50 Hz c_r is less well determined (σ ≈ 1.3 %); whatever the seed, each error lies within
    # 4 reported standard errors (a 4σ bound fails with probability 6e-5 per parameter).
    true = hydraulic_parameters(PAPER_MOUNT)
    names = ["k_r", "c_r", "m_M", "c_M", "k_M"]
    for seed in range(5):
        result = fit(measured(PAPER_MOUNT, band(1.0, 50.0), seed=seed), "hydraulic")
        err = np.abs(hydraulic_parameters(result.element) / true - 1)  # type: ignore[arg-type]
        sigma = np.array([result.relative_std[n] for n in names])
        assert np.all(err < 4 * sigma), (seed, err, sigma)


def test_maxwell_fit_recovers_a_two_branch_chain() -> None:
    result = fit(measured(CHAIN, band(), seed=9), "maxwell")
    assert result.order == 2 and set(result.criterion) >= {1, 2}  # two branches, chosen by BIC
    assert isinstance(result.element, Maxwell)
    got = [result.element.k0, *np.ravel(sorted(result.element.branches, key=lambda b: -b[1] / b[0]))]
    true = [CHAIN.k0, *np.ravel(CHAIN.branches)]
    # Standard errors 0.06-0.7 %: 2 % is ≥ 3 σ.
    assert got == pytest.approx(true, rel=0.02)
    assert result.passive and result.stable


def test_misfit_is_noted() -> None:
    result = fit(measured(PAPER_MOUNT, band(), seed=2), "maxwell", branches=2)
    assert any("does not describe these data" in note for note in result.notes)


# ---------------------------------------------------------------- results as system-file elements


SYSTEM = (ROOT / "examples" / "park_singh_sec52_hydraulic.yaml").read_text()


def with_element(spec: str) -> str:
    text, n = re.subn(r"    w: \{hydraulic: \{[^}]*\}\}", f"    w: {{{spec}}}", SYSTEM, count=1)
    assert n == 1
    return text


@pytest.mark.parametrize("model", ["rational", "hydraulic", "maxwell"])
def test_element_yaml_stands_as_an_element_in_a_system_file(model: str) -> None:
    result = fit(measured(PAPER_MOUNT if model != "maxwell" else CHAIN, band(), seed=10), model)  # type: ignore[arg-type]
    text = result.element_yaml()
    body = [line for line in text.splitlines() if not line.startswith("#")]
    assert len(body) == 1 and body[0].startswith(
        {"rational": "tf", "hydraulic": "hydraulic", "maxwell": "maxwell"}[model]
    )
    assert "|K_fit - K|/|K|" in text and "passive" in text and "Kramers-Kronig" in text
    system = loads(with_element(body[0]))
    loaded = system.mounts[0].elements[2]
    omega = 2 * np.pi * band(0.1, 200.0, 50)
    # 7 significant digits in the physical units; the tf coefficients are written exactly (repr).
    tol = 1e-12 if model == "rational" else 1e-6
    assert loaded.dynamic_stiffness(omega) == pytest.approx(result.element.dynamic_stiffness(omega), rel=tol)


def test_fitted_element_gives_the_same_response_by_methods_one_two_three() -> None:
    import mountlab

    result = fit(measured(PAPER_MOUNT, band(), seed=11), "hydraulic")
    system = loads(with_element(result.element_spec()))
    f = np.linspace(1.0, 40.0, 60)
    direct = mountlab.frf(system, f, "direct").response
    for method in ("tf", "mechanical"):
        other = mountlab.frf(system, f, method).response  # type: ignore[arg-type]
        assert np.max(np.abs(other - direct)) <= 1e-9 * np.max(np.abs(direct))


# ---------------------------------------------------------------- the example file


def test_example_file_is_the_documented_synthetic_data() -> None:
    # The recipe of examples/measured_hydromount.md, rounded as written (f 8, k 7, c 6 digits).
    f = np.logspace(np.log10(0.5), np.log10(100.0), 300)
    K = noisy(PAPER_MOUNT.dynamic_stiffness(2 * np.pi * f), 52)
    data = read_measured(EXAMPLE)
    assert data.f_hz == pytest.approx(f, rel=1e-7)
    assert data.K.real == pytest.approx(K.real, rel=1e-6)
    assert data.K.imag == pytest.approx(K.imag, rel=1e-5)


def test_example_file_fit_is_fast_and_recovers_the_mount() -> None:
    start = time.perf_counter()
    result = fit(read_measured(EXAMPLE), "hydraulic")
    elapsed = time.perf_counter() - start
    assert elapsed < 2.0  # typically 0.05 s (plus pint's first unit parse, ~0.4 s, when cold)
    assert hydraulic_parameters(result.element) == pytest.approx(hydraulic_parameters(PAPER_MOUNT), rel=0.02)  # type: ignore[arg-type]
    assert result.check.kk is not None and result.check.kk.causal
    assert result.check.noise == pytest.approx(NOISE, rel=0.2)
    # The output shown in examples/measured_hydromount.md is what the fit prints (but for the path; the
    # element's 7-digit numbers compared to 1e-6, as the last digit may differ between BLAS builds).
    doc = (ROOT / "examples" / "measured_hydromount.md").read_text(encoding="utf-8")
    shown = doc.split("```yaml\n")[1].split("```")[0].splitlines()
    printed = result.element_yaml().splitlines()
    assert [x for x in shown[:-1] if "# data:" not in x] == [x for x in printed[:-1] if "# data:" not in x]
    number = re.compile(r"[-+]?\d+\.?\d*(?:e[-+]?\d+)?")
    assert [float(x) for x in number.findall(shown[-1])] == pytest.approx(
        [float(x) for x in number.findall(printed[-1])], rel=1e-6
    )
    assert number.sub("#", shown[-1]) == number.sub("#", printed[-1])


# ---------------------------------------------------------------- errors


def test_unsorted_data_error_names_file_and_line(tmp_path: Path) -> None:
    path = tmp_path / "m.csv"
    rows = ["f [Hz],k [N/mm],c [N*s/m]"] + [f"{f:g},{500 + f:g},300" for f in np.linspace(1, 30, 20)]
    rows[8], rows[9] = rows[9], rows[8]
    path.write_text("\n".join(rows) + "\n")
    with pytest.raises(InputError, match=r"m\.csv:10: f: frequency .* is below the previous"):
        fit(read_measured(path), "hydraulic")


def test_bad_arguments() -> None:
    data = measured(CHAIN, band())
    with pytest.raises(InputError, match="unknown model"):
        fit(data, "spline")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="'order' is for the rational model"):
        fit(data, "hydraulic", order=3)
    with pytest.raises(InputError, match="only 3 points"):
        fit(data, f_range_hz=(1.0, 1.05))
