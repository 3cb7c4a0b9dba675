"""flexhex.identify (Rust, GIL released) vs the same SPDE in numpy on 262,144 x 6 float64,
side by side, and the call overhead of Hexapod.model() (target < 50 us).

Run: .venv-test/bin/python bench/py_identify_vs_numpy.py   (after scripts/test-python)
"""

import time
import timeit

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


def side_by_side(fs, reps):
    """Interleave the calls (one of each per round) so that a loaded machine slows all
    alike; the minimum over rounds of each."""
    t = {k: [] for k in fs}
    for _ in range(reps):
        for k, f in fs.items():
            t0 = time.perf_counter()
            f()
            t[k].append(time.perf_counter() - t0)
    return {k: min(v) for k, v in t.items()}


def main():
    rng = np.random.default_rng(1)
    n = 262_144
    a = rng.normal(size=(n, 6))
    x = np.diag([1.0, 2, 3, 4, 5, 6]) + 0.1
    b = a @ x + 0.01 * rng.normal(size=(n, 6))
    af, bf = np.asfortranarray(a), np.asfortranarray(b)

    def streamed():
        g = flexhex.Gram()
        g.add(a, b)
        return g.estimate()

    t = side_by_side({
        "flexhex": lambda: flexhex.identify(a, b),
        "numpy": lambda: spde_numpy(a, b),
        "flexhex_fortran": lambda: flexhex.identify(af, bf),
        "numpy_fortran": lambda: spde_numpy(af, bf),
        "gram_streamed": streamed,
    }, 40)
    diff = np.abs(flexhex.identify(a, b).estimate - spde_numpy(a, b)).max()
    print(f"identify 262144x6 spde: flexhex {t['flexhex']*1e3:.2f} ms, numpy {t['numpy']*1e3:.2f} ms, "
          f"numpy/flexhex = {t['numpy']/t['flexhex']:.2f} (max |diff| {diff:.1e})")
    print(f"  Fortran-order input (read in place, column by column) {t['flexhex_fortran']*1e3:.2f} ms, "
          f"fortran/C = {t['flexhex_fortran']/t['flexhex']:.2f}; numpy SPDE on the Fortran arrays "
          f"{t['numpy_fortran']*1e3:.2f} ms")
    print(f"  the library's streaming Gram.add (per-row push) + estimate {t['gram_streamed']*1e3:.2f} ms")
    h = flexhex.Hexapod.preset("uw")
    k = 2000
    t = min(timeit.repeat(lambda: h.model(), number=k, repeat=5)) / k
    print(f"Hexapod.model() call (cached per immutable hexapod): {t*1e6:.2f} us")
    t = min(timeit.repeat(lambda: h.model(about=[0.01, 0.0, 0.02]), number=k, repeat=5)) / k
    print(f"Hexapod.model(about=...) (J and Cartesian stiffness recomputed): {t*1e6:.1f} us")
    m = h.model()
    t = best(lambda: [m.mass_matrix for _ in range(k)], 5) / k
    print(f"Model.mass_matrix getter: {t*1e6:.2f} us")


if __name__ == "__main__":
    main()
