"""Samples of a study: every variant's parameter values, drawn up front from the seed.

All samples are generated at once, before any chunk is evaluated, so the same study file gives the same
values, bit for bit, on every executor and with any chunking (a chunk is a slice of this array).
Unit-hypercube points come from ``scipy.stats.qmc`` (lhs, sobol, halton, saltelli's Sobol base) or
numpy's ``Generator`` (random), and are mapped through each parameter's quantile function.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mountlab.model.study_spec import NORMAL_TRUNCATION_SIGMA, Parameter, Sampler

__all__ = ["sample_values", "unit_samples", "variant_count"]

FloatArray = NDArray[np.float64]


def unit_samples(sampler: Sampler, dimension: int) -> FloatArray:
    """Points in [0, 1)^d, shape (n, d) (random, lhs, sobol, halton) or Saltelli's (N (d + 2), d)."""
    kind, n, seed = sampler.kind, sampler.samples, sampler.seed
    if kind == "random":
        return np.random.default_rng(seed).random((n, dimension))
    from scipy.stats import qmc

    if kind == "lhs":
        return np.asarray(qmc.LatinHypercube(dimension, seed=np.random.default_rng(seed)).random(n))
    if kind == "halton":
        return np.asarray(qmc.Halton(dimension, scramble=True, seed=np.random.default_rng(seed)).random(n))
    if kind == "sobol":
        engine = qmc.Sobol(dimension, scramble=True, seed=np.random.default_rng(seed))
        return np.asarray(engine.random_base2(int(n).bit_length() - 1))
    if kind == "saltelli":
        return saltelli_rows(sampler, dimension)
    raise ValueError(f"no unit samples for sampler {kind!r}")


def saltelli_rows(sampler: Sampler, dimension: int) -> FloatArray:
    """Saltelli's scheme in SALib's row order: per base sample j, rows A_j, A_B^(1)_j ... A_B^(d)_j, B_j.

    A and B are the two halves of a scrambled Sobol sequence of dimension 2d; A_B^(i) is A with column i
    from B (Saltelli et al. 2010, as ``SALib.sample.sobol.sample`` with ``calc_second_order=False``).
    """
    from scipy.stats import qmc

    engine = qmc.Sobol(2 * dimension, scramble=True, seed=np.random.default_rng(sampler.seed))
    base = np.asarray(engine.random_base2(int(sampler.samples).bit_length() - 1))
    a, b = base[:, :dimension], base[:, dimension:]
    rows = np.empty((base.shape[0], dimension + 2, dimension))
    rows[:, 0] = a
    for i in range(dimension):
        rows[:, 1 + i] = a
        rows[:, 1 + i, i] = b[:, i]
    rows[:, -1] = b
    return rows.reshape(-1, dimension)


def _from_unit(parameter: Parameter, u: FloatArray) -> FloatArray:
    if parameter.distribution == "uniform":
        return np.asarray(parameter.low + (parameter.high - parameter.low) * u, dtype=float)
    from scipy.special import ndtr, ndtri

    # Truncated at ±NORMAL_TRUNCATION_SIGMA: the unit interval maps onto [Φ(−t), Φ(t)].
    lo, hi = ndtr(-NORMAL_TRUNCATION_SIGMA), ndtr(NORMAL_TRUNCATION_SIGMA)
    z = ndtri(lo + (hi - lo) * u)
    return np.asarray(parameter.mean + parameter.sigma * z, dtype=float)


def _product(axes: list[FloatArray]) -> FloatArray:
    """Full factorial, the last parameter varying fastest (``itertools.product`` order)."""
    grids = np.meshgrid(*axes, indexing="ij")
    return np.column_stack([g.reshape(-1) for g in grids]).reshape(-1, len(axes))


def sample_values(sampler: Sampler, parameters: tuple[Parameter, ...]) -> FloatArray:
    """Every variant's parameter values, shape (n_variants, n_parameters) (SI; factors for scales)."""
    d = len(parameters)
    if sampler.kind == "grid":
        axes = [np.linspace(p.grid_low, p.grid_high, p.levels) for p in parameters]
        return _product(axes)
    if sampler.kind == "corners":
        return _product([np.array([p.grid_low, p.grid_high]) for p in parameters])
    u = unit_samples(sampler, d)
    return np.column_stack([_from_unit(p, u[:, i]) for i, p in enumerate(parameters)]).reshape(-1, d)


def variant_count(sampler: Sampler, parameters: tuple[Parameter, ...]) -> int:
    """Number of variants the sampler gives (without drawing them)."""
    d = len(parameters)
    if sampler.kind == "grid":
        count = 1
        for p in parameters:
            count *= p.levels
        return count
    if sampler.kind == "corners":
        return 2**d
    if sampler.kind == "saltelli":
        return sampler.samples * (d + 2)
    return sampler.samples
