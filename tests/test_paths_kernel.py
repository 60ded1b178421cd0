"""Path-contribution and band-ranking kernels (analysis/_paths.py) on arrays."""

from __future__ import annotations

import numpy as np
import pytest

from mountlab.analysis._paths import octave_bands, path_contributions, rank_bands
from mountlab.errors import InputError


def test_contributions_sum_to_the_receptance_times_the_node_forces() -> None:
    rng = np.random.default_rng(13)
    n_f, n_t, n_nodes = 7, 2, 3
    h = rng.normal(size=(n_f, n_t, 3 * n_nodes)) + 1j * rng.normal(size=(n_f, n_t, 3 * n_nodes))
    node = np.array([0, 0, 0, 2, 2, 2, 1])  # two tri-axial mounts and one single element
    d = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    directions = np.vstack([d, d, d[:1]])
    forces = rng.normal(size=(n_f, 7)) + 1j * rng.normal(size=(n_f, 7))
    c = path_contributions(h, forces, directions, node)
    # Independent: the node forces g_n = Σ_j d_j F_j in global axes, then y = H g.
    g = np.zeros((n_f, 3 * n_nodes), dtype=complex)
    for j in range(7):
        g[:, 3 * node[j] : 3 * node[j] + 3] += forces[:, j, None] * directions[j]
    y = np.einsum("ftn,fn->ft", h, g)
    # Tolerance: the same sums in another order; O(10) terms of O(1), rounding ~1e-15.
    np.testing.assert_allclose(c.sum(axis=2), y, rtol=0, atol=1e-12)
    # One element's contribution by hand: H_t,(node,·) · d_j F_j.
    j = 6
    np.testing.assert_allclose(c[:, 1, j], (h[:, 1, 3:6] @ directions[j]) * forces[:, j], atol=1e-14)


def test_rank_bands_rms_share_and_order_by_hand() -> None:
    f = np.linspace(10.0, 20.0, 11)
    # Path a: constant 3; path b: constant −1 (cancels part of a); total 2.
    c = np.stack([np.full(f.size, 3.0 + 0j), np.full(f.size, -1.0 + 0j)], axis=1)
    total = c.sum(axis=1)
    r = rank_bands(f, c, total, ("a.u", "b.w"), bands_hz=[[10.0, 20.0], [30.0, 40.0]])
    assert r.bands_hz.tolist() == [[10.0, 20.0]]  # the empty band is left out
    # RMS of a constant is its magnitude; shares Re(c conj y)/|y|² = 3·2/4 and −1·2/4.
    np.testing.assert_allclose(r.rms[0], [3.0, 1.0], rtol=1e-14)
    np.testing.assert_allclose(r.share[0], [1.5, -0.5], rtol=1e-14)
    np.testing.assert_allclose(r.total_rms, [2.0], rtol=1e-14)
    assert r.order[0].tolist() == [0, 1]
    assert [p["path"] for p in r.to_dict()["bands"][0]["paths"]] == ["a.u", "b.w"]  # type: ignore[index]


def test_rms_weights_by_frequency_not_by_grid_point() -> None:
    # |c|² = f on a grid dense at the low end: ∫ f df / (b − a) = (b² − a²) / (2 (b − a)) = (a + b)/2.
    f = np.concatenate([np.linspace(1.0, 2.0, 2001), np.linspace(2.0, 9.0, 8)[1:]])
    c = np.sqrt(f)[:, None].astype(complex)
    r = rank_bands(f, c, c[:, 0], ("p",), bands_hz=[[1.0, 9.0]])
    # Tolerance: the trapezoidal rule is exact for a linear integrand; rounding only.
    np.testing.assert_allclose(r.rms[0, 0], np.sqrt(5.0), rtol=1e-12)


def test_octave_bands_are_base_two_around_1_khz() -> None:
    bands = octave_bands([20.0, 100.0])
    centres = np.sqrt(bands[:, 0] * bands[:, 1])
    # 1000 · 2^k for k = −6 … −3: 15.625, 31.25, 62.5, 125 Hz (the nominal 16, 31.5, 63, 125).
    np.testing.assert_allclose(centres, [15.625, 31.25, 62.5, 125.0], rtol=1e-14)
    np.testing.assert_allclose(bands[:, 1] / bands[:, 0], 2.0, rtol=1e-14)
    with pytest.raises(InputError, match="above 0 Hz"):
        octave_bands([0.0])
    with pytest.raises(InputError, match="no band holds"):
        rank_bands([1.0, 2.0], np.ones((2, 1)), np.ones(2), ("p",), bands_hz=[[5.0, 6.0]])
