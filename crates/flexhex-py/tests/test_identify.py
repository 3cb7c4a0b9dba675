"""SPDE vs a numpy implementation (Chen 2001 eq. 3.11: X = P^-1 # Q), streaming Gram."""

import pickle

import numpy as np
import pytest

import flexhex


def sqrtm_spd(m):
    w, v = np.linalg.eigh((m + m.T) / 2)
    return (v * np.sqrt(w)) @ v.T


def spde_numpy(a, b):
    """Geometric mean P^-1 # Q = P^-1/2 (P^1/2 Q P^1/2)^1/2 P^-1/2 (Chen 2001 eq. 3.11)."""
    p = a.T @ a
    q = b.T @ b
    ph = sqrtm_spd(p)
    phi = np.linalg.inv(ph)
    return phi @ sqrtm_spd(ph @ q @ ph) @ phi


def test_spde_equals_numpy_geometric_mean_chen2001_eq3_11(record):
    a, b, _ = record
    got = flexhex.identify(a, b, method="spde")
    np.testing.assert_allclose(got.estimate, spde_numpy(a, b), rtol=1e-9, atol=1e-12)
    assert got.standard_error is None
    assert got.samples == a.shape[0]


def test_spde_solves_riccati_x_p_x_equals_q(record):
    a, b, _ = record
    x = flexhex.identify(a, b).estimate
    np.testing.assert_allclose(x @ (a.T @ a) @ x, b.T @ b, rtol=1e-8)


def test_ols_and_standard_error_match_numpy_lstsq(record):
    a, b, _ = record
    got = flexhex.identify(a, b, method="ols")
    x, *_ = np.linalg.lstsq(a, b, rcond=None)
    np.testing.assert_allclose(got.estimate, x, rtol=1e-9, atol=1e-12)
    resid = b - a @ x
    s2 = (resid**2).sum(axis=0) / (a.shape[0] - a.shape[1])
    se = np.sqrt(np.outer(np.diag(np.linalg.inv(a.T @ a)), s2))
    np.testing.assert_allclose(got.standard_error, se, rtol=1e-6)


def test_non_contiguous_input_gives_the_same_estimate(record):
    a, b, _ = record
    af = np.asfortranarray(a)
    np.testing.assert_allclose(
        flexhex.identify(af, b).estimate, flexhex.identify(a, b).estimate, rtol=1e-12
    )


@pytest.mark.parametrize("chunk", [1, 7, 4096, 100000])
def test_chunked_gram_add_equals_one_call(record, chunk):
    a, b, _ = record
    one = flexhex.Gram()
    one.add(a, b)
    many = flexhex.Gram()
    for k in range(0, a.shape[0], chunk):
        many.add(a[k : k + chunk], b[k : k + chunk])
    assert many.samples == one.samples == a.shape[0]
    for m1, m2 in zip(one.matrices(), many.matrices()):
        np.testing.assert_array_equal(m1, m2)
    np.testing.assert_array_equal(one.estimate("spde").estimate, many.estimate("spde").estimate)


def test_gram_pickle_round_trip(record):
    a, b, _ = record
    g = flexhex.Gram()
    g.add(a, b)
    g2 = pickle.loads(pickle.dumps(g))
    assert g2.samples == g.samples
    np.testing.assert_array_equal(g2.estimate().estimate, g.estimate().estimate)


def test_identification_pickle_round_trip(record):
    a, b, _ = record
    r = flexhex.identify(a, b, method="ols")
    r2 = pickle.loads(pickle.dumps(r))
    assert r2 == r
    np.testing.assert_array_equal(r2.standard_error, r.standard_error)


def test_data_errors():
    with pytest.raises(flexhex.DataError):
        flexhex.identify(np.zeros((10, 6)), np.zeros((10, 5)))
    bad = np.ones((100, 6))
    bad[3, 2] = np.nan
    with pytest.raises(flexhex.DataError, match="NaN|non-finite|finite"):
        flexhex.identify(bad, np.ones((100, 6)))
    with pytest.raises(flexhex.DataError, match="method"):
        flexhex.identify(np.eye(6), np.eye(6), method="nope")
    with pytest.raises(flexhex.FlexhexError):
        flexhex.Gram().estimate()
    assert issubclass(flexhex.DataError, flexhex.FlexhexError)
    assert issubclass(flexhex.NumericalError, flexhex.FlexhexError)
    assert issubclass(flexhex.ConfigError, flexhex.FlexhexError)
