#!/usr/bin/env python3
"""Reference values for flexhex's lti module, from python-control + slycot and scipy.

Run (needs numpy, scipy, control, slycot):
    /work/pyref/bin/python tests/data/lti/make_reference.py
or on a fresh machine:
    python3 -m venv /tmp/ltiref && /tmp/ltiref/bin/pip install numpy scipy control slycot
    /tmp/ltiref/bin/python tests/data/lti/make_reference.py

Writes tests/data/lti/reference.json and tests/data/lti/bench_systems.json (deterministic:
numpy default_rng seeds below).
"""
import json
import os
import sys

import numpy as np
import scipy
import scipy.linalg as sla
import scipy.signal as sig
import control
import slycot

HERE = os.path.dirname(os.path.abspath(__file__))


def random_poles(rng, n, lwmin=-1.0, lzmin=-3.0):
    """n continuous poles: real ones and lightly to well damped complex pairs
    (natural frequency 10**U(lwmin, 3) rad/s, damping ratio 10**U(lzmin, -0.3))."""
    poles = []
    while len(poles) < n:
        if n - len(poles) >= 2 and rng.random() < 0.7:
            wn = 10 ** rng.uniform(lwmin, 3)
            zeta = 10 ** rng.uniform(lzmin, -0.3)
            re = -zeta * wn
            im = wn * np.sqrt(1 - zeta ** 2)
            poles += [complex(re, im), complex(re, -im)]
        else:
            poles.append(complex(-(10 ** rng.uniform(lwmin, 2.5)), 0.0))
    return poles


def real_block_diag(poles):
    n = len(poles)
    a = np.zeros((n, n))
    i = 0
    while i < n:
        p = poles[i]
        if p.imag != 0:
            a[i:i + 2, i:i + 2] = [[p.real, p.imag], [-p.imag, p.real]]
            i += 2
        else:
            a[i, i] = p.real
            i += 1
    return a


def random_system(rng, n, m, p, with_d, dt=None):
    # discrete systems: keep poles away from the unit circle (python-control calls
    # |p| within 1e-5 of 1 "on the circle" and returns inf)
    poles = random_poles(rng, n) if dt is None else random_poles(rng, n, 0.0, -2.0)
    lam = real_block_diag(poles)
    t = rng.standard_normal((n, n)) + 2.0 * np.eye(n)
    a = t @ lam @ np.linalg.inv(t)
    b = rng.standard_normal((n, m))
    c = rng.standard_normal((p, n))
    d = rng.standard_normal((p, m)) * 0.5 if with_d else np.zeros((p, m))
    if dt is not None:
        # discretize by ZOH to get a discrete system with poles exp(p dt)
        ad, bd, cd, dd, _ = sig.cont2discrete((a, b, c, d), dt, method="zoh")
        return ad, bd, cd, dd
    return a, b, c, d


def tolist(x):
    return np.asarray(x, dtype=float).tolist()


def main():
    specs = [
        # (n, m, p, with_d, dt)
        (1, 1, 1, False, None), (2, 1, 1, True, None), (3, 2, 1, False, None),
        (4, 2, 2, True, None), (5, 1, 3, False, None), (6, 3, 3, False, None),
        (8, 2, 4, True, None), (10, 4, 2, False, None), (12, 6, 6, False, None),
        (14, 3, 5, True, None), (16, 6, 6, False, None), (18, 2, 2, True, None),
        (20, 5, 4, False, None), (22, 6, 6, True, None), (24, 6, 6, False, None),
        (24, 4, 3, True, None),
        (6, 2, 2, False, 0.01), (9, 3, 2, True, 0.005), (12, 6, 6, False, 0.002),
        (24, 3, 3, True, 0.001),
    ]
    systems = []
    for k, (n, m, p, with_d, dt) in enumerate(specs):
        rng = np.random.default_rng(1000 + k)
        a, b, c, d = random_system(rng, n, m, p, with_d, dt)
        sys_ = control.ss(a, b, c, d) if dt is None else control.ss(a, b, c, d, dt)
        gpeak, fpeak = control.linfnorm(sys_, tol=1e-10)
        hinf_default = control.norm(sys_, "inf")
        entry = {
            "name": f"sys{k:02d}",
            "a": tolist(a), "b": tolist(b), "c": tolist(c), "d": tolist(d),
            "dt": dt,
            "hinf": float(gpeak),
            "hinf_peak_rad_s": float(fpeak),
            "hinf_control_norm_default_tol": float(hinf_default),
        }
        if dt is None and not with_d:
            entry["h2"] = float(control.norm(sys_, 2))
        elif dt is not None:
            entry["h2"] = float(control.norm(sys_, 2))
        else:
            entry["h2"] = None
        # controllability Gramian
        if dt is None:
            entry["gramian"] = tolist(sla.solve_continuous_lyapunov(a, -b @ b.T))
        else:
            entry["gramian"] = tolist(sla.solve_discrete_lyapunov(a, b @ b.T))
        # frequency response at 12 log-spaced frequencies (Hz)
        if dt is None:
            f = np.logspace(-2, 3, 12)
        else:
            f = np.linspace(0.0, 0.49 / dt, 12)
        fr = control.frequency_response(sys_, 2 * np.pi * f)
        h = np.asarray(fr.frdata).reshape(p, m, len(f))
        entry["freq_hz"] = tolist(f)
        entry["fresp_re"] = tolist(h.real)  # [out][in][freq]
        entry["fresp_im"] = tolist(h.imag)
        entry["poles_abs_max"] = float(np.max(np.abs(np.linalg.eigvals(a))))
        systems.append(entry)

    # Sylvester A X + X B = C for pairs of the continuous systems
    sylv = []
    for i, j in [(2, 4), (5, 6), (8, 3), (11, 9), (14, 12)]:
        rng = np.random.default_rng(5000 + i)
        a = np.array(systems[i]["a"])
        bm = np.array(systems[j]["a"])
        cm = rng.standard_normal((a.shape[0], bm.shape[0]))
        x = sla.solve_sylvester(a, bm, cm)
        sylv.append({"a": tolist(a), "b": tolist(bm), "c": tolist(cm), "x": tolist(x)})

    # cont2discrete, ZOH and bilinear
    c2d = []
    for i in [1, 3, 6, 9, 13]:
        s = systems[i]
        mats = tuple(np.array(s[k]) for k in "abcd")
        dt = 0.005
        z = sig.cont2discrete(mats, dt, method="zoh")
        t = sig.cont2discrete(mats, dt, method="bilinear")
        c2d.append({"system": i, "dt": dt,
                    "zoh": [tolist(v) for v in z[:4]],
                    "bilinear": [tolist(v) for v in t[:4]]})

    # dlsim on the discrete systems
    dls = []
    for i in [16, 17, 18]:
        s = systems[i]
        rng = np.random.default_rng(7000 + i)
        m = len(s["b"][0])
        u = rng.standard_normal((300, m))
        x0 = rng.standard_normal(len(s["a"]))
        _, y, _ = sig.dlsim((np.array(s["a"]), np.array(s["b"]), np.array(s["c"]),
                            np.array(s["d"]), s["dt"]), u, x0=x0)
        dls.append({"system": i, "u": tolist(u), "x0": tolist(x0), "y": tolist(y)})

    ref = {
        "generated_by": "tests/data/lti/make_reference.py",
        "versions": {"numpy": np.__version__, "scipy": scipy.__version__,
                     "control": control.__version__, "slycot": slycot.__version__,
                     "python": sys.version.split()[0]},
        "hinf_reference": "control.linfnorm(sys, tol=1e-10) (slycot AB13DD); peak in rad/s",
        "systems": systems, "sylvester": sylv, "c2d": c2d, "dlsim": dls,
    }
    with open(os.path.join(HERE, "reference.json"), "w") as fh:
        json.dump(ref, fh)

    # Benchmark systems: 12-state 6x6 discrete (5 kHz ZOH), 24-state 6x6 continuous.
    rng = np.random.default_rng(42)
    a, b, c, d = random_system(rng, 12, 6, 6, True, dt=2e-4)
    rng = np.random.default_rng(43)
    a24, b24, c24, d24 = random_system(rng, 24, 6, 6, False)
    bench = {
        "dlsim_12": {"a": tolist(a), "b": tolist(b), "c": tolist(c), "d": tolist(d), "dt": 2e-4},
        "hinf_24": {"a": tolist(a24), "b": tolist(b24), "c": tolist(c24), "d": tolist(d24)},
    }
    with open(os.path.join(HERE, "bench_systems.json"), "w") as fh:
        json.dump(bench, fh)
    print(f"wrote {len(systems)} systems")


if __name__ == "__main__":
    main()
