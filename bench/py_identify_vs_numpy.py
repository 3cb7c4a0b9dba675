"""flexhex.identify (Rust, GIL released) vs the same SPDE in numpy on 262,144 x 6 float64,
side by side, and the call overhead of Hexapod.model() (target < 50 us).

Run: .venv-test/bin/python bench/py_identify_vs_numpy.py   (after scripts/test-python)
"""

import time

import numpy as np

import flexhex


def sqrtm_spd(m):
    w, v = np.linalg.eigh((m + m.T) / 2)
    return (v * np.sqrt(w)) @ v.T


def spde_numpy(a, b):
    """P^-1 # Q (Chen 2001 eq. 3.11) from the Gram matrices P = A^T A, Q = B^T B."""
    p = a.T @ a
    q = b.T @ b
    ph = sqrtm_spd(p)
    phi = np.linalg.inv(ph)
    return phi @ sqrtm_spd(ph @ q @ ph) @ phi


def best(f, reps):
    t = []
    for _ in range(reps):
        t0 = time.perf_counter()
        f()
        t.append(time.perf_counter() - t0)
    return min(t)


def main():
    rng = np.random.default_rng(1)
    n = 262_144
    a = rng.normal(size=(n, 6))
    x = np.diag([1.0, 2, 3, 4, 5, 6]) + 0.1
    b = a @ x + 0.01 * rng.normal(size=(n, 6))
    t_rs = best(lambda: flexhex.identify(a, b), 20)
    t_np = best(lambda: spde_numpy(a, b), 20)
    diff = np.abs(flexhex.identify(a, b).estimate - spde_numpy(a, b)).max()
    print(f"identify 262144x6 spde: flexhex {t_rs*1e3:.2f} ms, numpy {t_np*1e3:.2f} ms, "
          f"numpy/flexhex = {t_np/t_rs:.2f} (max |diff| {diff:.1e})")
    h = flexhex.Hexapod.preset("uw")
    k = 2000
    t = best(lambda: [h.model() for _ in range(k)], 5) / k
    print(f"Hexapod.model() call (cached per immutable hexapod): {t*1e6:.2f} us")
    t = best(lambda: [h.model(about=[0.0, 0.0, 0.0]) for _ in range(k)], 5) / k
    print(f"Hexapod.model(about=...) (computed each call): {t*1e6:.1f} us")
    m = h.model()
    t = best(lambda: [m.mass_matrix for _ in range(k)], 5) / k
    print(f"Model.mass_matrix getter: {t*1e6:.2f} us")


if __name__ == "__main__":
    main()
