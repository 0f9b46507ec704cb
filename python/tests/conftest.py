"""Shared helpers: the project's data folder, random geometry, numerical Jacobians."""

import pathlib

import numpy as np
import pytest

DATA = pathlib.Path(__file__).resolve().parents[2] / "data" / "posegraph"


@pytest.fixture
def rng():
    return np.random.default_rng(20261223)


def numerical_jacobian(f, x, retract, local, dim, step=1e-6):
    """Central differences of ``f`` at ``x`` in ``x``'s tangent space: columns ``∂ local(f(x), f(x ⊕ δ)) / ∂δ``."""
    fx = f(x)
    cols = []
    for j in range(dim):
        d = np.zeros(dim)
        d[j] = step
        plus = local(fx, f(retract(x, d)))
        minus = local(fx, f(retract(x, -d)))
        cols.append((np.asarray(plus) - np.asarray(minus)) / (2 * step))
    return np.column_stack(cols)
