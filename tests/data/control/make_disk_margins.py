"""Reference disk margins from python-control's `disk_margins` (python-control >= 0.10.1,
slycot for the MIMO mu bound, AB13MD).

Writes `disk_margins_reference.json`:
  * `random`: random MIMO loops L (state space A, B, C, D; n = 2 and 3 loops; seeds 1..6)
    on a log grid `omega` (rad/s): multi-loop (DM, DGM, DPM) worst case and DM per
    frequency, and the loop-at-a-time (single-loop) margins of each loop i with the others
    closed (the SISO loop (1 - S_ii)/S_ii, S = (I + L)^-1), skew 0 and, for
    two loops, skew 0.5 and -0.5;
  * `example` (when `control_example.json`, the output of
    `flexhex control --design design_example.toml --json`, is present next to this file):
    its per-channel continuous loops P_i K_i (the `loop_tf` num/den of the JSON) as
    transfer functions, single-loop margins per channel and the multi-loop margin of
    diag(L_i), on the JSON's grid `disk_margins.omega_rad_s`.

Run: python3 -m venv /tmp/v && /tmp/v/bin/pip install control numpy scipy slycot &&
     /tmp/v/bin/python make_disk_margins.py
"""
import json
import os

import control
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def margins(L, omega, skew=0.0):
    dm, dgm, dpm = control.disk_margins(L, omega, skew=skew, returnall=True)
    w = control.disk_margins(L, omega, skew=skew)
    return {
        "alpha": float(w[0]),
        "gain_margin_db": float(w[1]),
        "phase_margin_deg": float(w[2]),
        "alpha_curve": [float(v) for v in np.atleast_1d(dm)],
    }


def random_loop(seed, n, nx):
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((nx, nx))
    # shift to stability
    ev = np.linalg.eigvals(a)
    a = a - (max(ev.real) + 0.5) * np.eye(nx)
    b = rng.standard_normal((nx, n))
    c = rng.standard_normal((n, nx))
    d = 0.1 * rng.standard_normal((n, n))
    return a, b, c, d


def main():
    out = {"python_control": control.__version__, "numpy": np.__version__, "random": []}
    omega = np.logspace(-2, 2, 300)
    for seed, n in [(1, 2), (2, 2), (3, 2), (4, 3), (5, 3), (6, 3)]:
        a, b, c, d = random_loop(seed, n, 4)
        L = control.ss(a, b, c, d)
        case = {
            "seed": seed,
            "loops": n,
            "a": a.tolist(),
            "b": b.tolist(),
            "c": c.tolist(),
            "d": d.tolist(),
            "omega": omega.tolist(),
            "multi": {"0": margins(L, omega, 0.0)},
            "single": [],
        }
        if n == 2:
            case["multi"]["0.5"] = margins(L, omega, 0.5)
            case["multi"]["-0.5"] = margins(L, omega, -0.5)
        S = control.feedback(control.ss([], [], [], np.eye(n)), L)
        for i in range(n):
            # loop-at-a-time: loop i broken, the others closed; its sensitivity is S_ii
            si = control.ss2tf(S[i, i])
            case["single"].append(margins(control.minreal((1 - si) / si, verbose=False), omega, 0.0))
        out["random"].append(case)
    ex = os.path.join(HERE, "control_example.json")
    if os.path.exists(ex):
        rep = json.load(open(ex))
        om = np.array(rep["disk_margins"]["omega_rad_s"])
        loops = [control.tf(ch["loop_tf"]["num"], ch["loop_tf"]["den"]) for ch in rep["channels"]]
        single = [margins(l, om) for l in loops]
        mimo = control.append(*[control.ss(l) for l in loops])
        out["example"] = {
            "single": [{k: v for k, v in s.items() if k != "alpha_curve"} for s in single],
            "multi": {k: v for k, v in margins(mimo, om).items() if k != "alpha_curve"},
        }
    def clean(v):
        # JSON has no infinity: write it as the string "inf"
        if isinstance(v, float) and np.isinf(v):
            return "inf" if v > 0 else "-inf"
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        if isinstance(v, list):
            return [clean(x) for x in v]
        return v

    with open(os.path.join(HERE, "disk_margins_reference.json"), "w") as f:
        json.dump(clean(out), f, indent=1)


if __name__ == "__main__":
    main()
