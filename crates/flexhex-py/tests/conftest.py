import numpy as np
import pytest

import flexhex


@pytest.fixture(scope="session")
def uw():
    return flexhex.Hexapod.preset("uw")


@pytest.fixture(scope="session")
def record():
    """A synthetic A X = B + noise record with X SPD (seeded)."""
    rng = np.random.default_rng(7)
    n, N = 6, 20000
    L = rng.normal(size=(n, n))
    X = L @ L.T + n * np.eye(n)
    A = rng.normal(size=(N, n))
    B = A @ X + 0.01 * rng.normal(size=(N, n))
    return A, B, X
