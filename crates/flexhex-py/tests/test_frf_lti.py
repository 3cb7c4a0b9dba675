"""frf vs scipy.signal.csd; lti_norm vs python-control."""

import pickle

import numpy as np
import pytest
import scipy.signal

import flexhex


def test_frf_siso_equals_scipy_csd_ratio():
    rng = np.random.default_rng(3)
    n, fs, nps = 1 << 14, 1000.0, 256
    u = rng.normal(size=n)
    y = scipy.signal.lfilter([0.2, 0.3], [1.0, -0.6], u) + 0.01 * rng.normal(size=n)
    r = flexhex.frf(u[:, None], y[:, None], fs, nps)
    f, puu = scipy.signal.csd(u, u, fs=fs, nperseg=nps)
    _, puy = scipy.signal.csd(u, y, fs=fs, nperseg=nps)
    _, coh = scipy.signal.coherence(u, y, fs=fs, nperseg=nps)
    np.testing.assert_allclose(r.frequencies_hz, f, rtol=1e-12)
    assert r.h.shape == (nps // 2 + 1, 1, 1)
    np.testing.assert_allclose(r.h[:, 0, 0], puy / puu, rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(r.coherence[:, 0, 0], coh, rtol=1e-8, atol=1e-12)


def test_frf_mimo_shape_and_h1_against_scipy():
    rng = np.random.default_rng(4)
    n, fs, nps = 1 << 14, 500.0, 128
    u = rng.normal(size=(n, 2))
    y = np.column_stack(
        [u[:, 0] + 0.5 * u[:, 1], 2.0 * u[:, 1], np.roll(u[:, 0], 1) - u[:, 1]]
    )
    r = flexhex.frf(u, y, fs, nps)
    assert r.h.shape == (nps // 2 + 1, 3, 2)
    nf = nps // 2 + 1
    suu = np.zeros((nf, 2, 2), complex)
    syu = np.zeros((nf, 3, 2), complex)
    for j in range(2):
        for l in range(2):
            # scipy.signal.csd(x, y) = conj(X) Y: S_uu[j,l] = E[U_j U_l^*] = csd(u_l, u_j).
            suu[:, j, l] = scipy.signal.csd(u[:, l], u[:, j], fs=fs, nperseg=nps)[1]
        for i in range(3):
            syu[:, i, j] = scipy.signal.csd(u[:, j], y[:, i], fs=fs, nperseg=nps)[1]
    h = np.einsum("kij,kjl->kil", syu, np.linalg.inv(suu))
    np.testing.assert_allclose(r.h, h, rtol=1e-7, atol=1e-10)
    r2 = pickle.loads(pickle.dumps(r))
    np.testing.assert_array_equal(r2.h, r.h)


def test_frf_bad_input_raises_data_error():
    with pytest.raises(flexhex.DataError):
        flexhex.frf(np.ones((100, 1)), np.ones((100, 1)), 100.0, 1024)


def test_lti_norm_equals_python_control():
    control = pytest.importorskip("control")
    rng = np.random.default_rng(5)
    nx = 6
    a = rng.normal(size=(nx, nx))
    a -= (np.max(np.linalg.eigvals(a).real) + 0.5) * np.eye(nx)
    b = rng.normal(size=(nx, 2))
    # Square (2 x 2): python-control's norm without slycot mishandles non-square systems.
    c = rng.normal(size=(2, nx))
    d = np.zeros((2, 2))
    got = flexhex.lti_norm(a, b, c, d)
    sys = control.ss(a, b, c, d)
    assert got["stable"] is True
    np.testing.assert_allclose(got["hinf"], control.norm(sys, p="inf"), rtol=1e-6)
    np.testing.assert_allclose(got["h2"], control.norm(sys, p=2), rtol=1e-8)
    # sigma_max at the peak frequency equals the norm.
    w = 2 * np.pi * got["peak_frequency_hz"]
    g = c @ np.linalg.solve(1j * w * np.eye(nx) - a, b) + d
    np.testing.assert_allclose(np.linalg.svd(g, compute_uv=False)[0], got["hinf"], rtol=1e-8)


def test_lti_norm_unstable_and_errors():
    got = flexhex.lti_norm(np.array([[1.0]]), np.eye(1), np.eye(1), np.zeros((1, 1)))
    assert got == {"hinf": None, "peak_frequency_hz": None, "h2": None, "stable": False}
    with pytest.raises(flexhex.DataError):
        flexhex.lti_norm(np.eye(2), np.eye(3), np.eye(2), np.zeros((2, 3)))
