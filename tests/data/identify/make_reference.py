#!/usr/bin/env python3
"""Reference values for the identification estimators, computed with scipy.

Writes reference.json next to this script: a noisy 6x6 problem A X ~ B (60 samples, noise on
both sides, seed 20240501) and its
  - symmetric Procrustes estimate: scipy.linalg.solve_continuous_lyapunov(P, A^T B + B^T A),
  - SPDE: the geometric mean P^-1 # Q = P^-1/2 (P^1/2 Q P^1/2)^1/2 P^-1/2 with scipy.linalg.sqrtm,
  - OLS: numpy.linalg.lstsq(A, B).
Run: python3 tests/data/identify/make_reference.py  (needs numpy, scipy)
"""
import json
from pathlib import Path

import numpy as np
import scipy
import scipy.linalg as sl

rng = np.random.default_rng(20240501)
n, m = 6, 60
Q0, _ = np.linalg.qr(rng.standard_normal((n, n)))
X0 = Q0 @ np.diag(np.linspace(1.0, 20.0, n)) @ Q0.T
A0 = rng.standard_normal((m, n))
A = A0 + 0.2 * rng.standard_normal((m, n))
B = A0 @ X0 + 0.5 * rng.standard_normal((m, n))
P, Q = A.T @ A, B.T @ B
sp = sl.solve_continuous_lyapunov(P, A.T @ B + B.T @ A)
Ph = sl.sqrtm(P).real
Phi = np.linalg.inv(Ph)
spde = Phi @ sl.sqrtm(Ph @ Q @ Ph).real @ Phi
ols = np.linalg.lstsq(A, B, rcond=None)[0]
out = {
    "made_by": "tests/data/identify/make_reference.py",
    "numpy": np.__version__,
    "scipy": scipy.__version__,
    "a": A.tolist(),
    "b": B.tolist(),
    "x_true": X0.tolist(),
    "symmetric_procrustes": ((sp + sp.T) / 2).tolist(),
    "spde": ((spde + spde.T) / 2).tolist(),
    "ols": ols.tolist(),
}
(Path(__file__).parent / "reference.json").write_text(json.dumps(out, indent=1) + "\n")
