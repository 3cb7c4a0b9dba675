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


@pytest.mark.parametrize("method", ["spde", "ols", "procrustes"])
def test_fortran_order_is_read_in_place_and_equals_c_order_bit_for_bit(method):
    """262,144 x 6 column-major arrays (read column by column, no copy) give the very same
    estimate as their C-order copies: the same blocks, the same sums (Chen 2001 eq. 3.1)."""
    rng = np.random.default_rng(11)
    a = rng.normal(size=(262_144, 6))
    b = a @ (np.diag([1.0, 2, 3, 4, 5, 6]) + 0.1) + 0.01 * rng.normal(size=a.shape)
    af, bf = np.asfortranarray(a), np.asfortranarray(b)
    assert af.flags.f_contiguous and not af.flags.c_contiguous
    want = flexhex.identify(a, b, method=method)
    for x, y in [(af, bf), (af, b), (a, bf)]:
        got = flexhex.identify(x, y, method=method)
        np.testing.assert_array_equal(got.estimate, want.estimate)
        if want.standard_error is not None:
            np.testing.assert_array_equal(got.standard_error, want.standard_error)
    # Strided views (neither order) are copied once and still agree.
    np.testing.assert_array_equal(flexhex.identify(a[::2], b[::2]).estimate,
                                  flexhex.identify(np.ascontiguousarray(a[::2]), np.ascontiguousarray(b[::2])).estimate)
    # The streaming Gram takes Fortran chunks too (same matrices as C chunks).
    gc, gf = flexhex.Gram(), flexhex.Gram()
    for k in range(0, 20_000, 7_000):
        gc.add(a[k:k + 7_000], b[k:k + 7_000])
        gf.add(np.asfortranarray(a[k:k + 7_000]), np.asfortranarray(b[k:k + 7_000]))
    for m1, m2 in zip(gc.matrices(), gf.matrices()):
        np.testing.assert_array_equal(m1, m2)


def test_fortran_non_finite_entry_is_named_like_c_order():
    a = np.ones((1000, 6)) + np.arange(6)
    b = a.copy()
    a[417, 4] = np.nan
    with pytest.raises(flexhex.DataError) as c_err:
        flexhex.identify(a, b)
    with pytest.raises(flexhex.DataError) as f_err:
        flexhex.identify(np.asfortranarray(a), np.asfortranarray(b))
    assert str(c_err.value) == str(f_err.value)
    assert "417" in str(f_err.value)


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
