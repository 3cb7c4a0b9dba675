#!/usr/bin/env python3
"""Side-by-side timing of flexhex's lti module against scipy / python-control + slycot.

    python3 bench/lti_vs_python.py            # creates bench/.venv on first run

1. dlsim: our DiscreteSimulator vs scipy.signal.dlsim on the 12-state, 6-input, 6-output
   discrete system `dlsim_12` of tests/data/lti/bench_systems.json, 262,144 steps
   (target: >= 50x faster).
2. H-infinity norm: our hinf_norm (tol 1e-10, and 1e-6) vs control.norm(sys, 'inf')
   (slycot AB13DD, python-control's default tol 1e-6) and control.linfnorm(sys, 1e-10) on
   the 24-state 6x6 system `hinf_24` (target: >= 1.5x at tol 1e-10), ours and slycot
   interleaved in ROUNDS (default 7) rounds.

Our side is timed by the example binary crates/flexhex/examples/lti_timing.rs (built here
with `cargo build --release --example lti_timing`), best of several repetitions; the Python
side likewise, best of several. Prints a table and the ratios, and writes the figures as
JSON to bench/lti_vs_python.json.
"""
import benchvenv  # noqa: E402  (bench/ is on sys.path when run as a script)
import json
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def ensure_venv():
    benchvenv.ensure(['numpy', 'scipy', 'control', 'slycot'])


def best_of(f, reps):
    best = float("inf")
    out = None
    for _ in range(reps):
        t = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t)
    return best, out


def main():
    ensure_venv()
    import numpy as np
    import scipy.signal as sig
    import control

    steps = 262_144
    path = os.path.join(ROOT, "tests", "data", "lti", "bench_systems.json")
    bench = json.load(open(path))

    env = dict(os.environ)
    env.setdefault("CARGO_BUILD_JOBS", "1")
    subprocess.check_call(["cargo", "build", "--release", "--quiet", "--example", "lti_timing"],
                          cwd=ROOT, env=env)
    target = env.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
    exe = os.path.join(target, "release", "examples", "lti_timing")
    s = bench["dlsim_12"]
    a, b, c, d = (np.array(s[k]) for k in "abcd")
    u = np.sin(np.arange(steps * 6, dtype=float) * 0.6180339887).reshape(steps, 6)
    t_dlsim, (_, y, _) = best_of(lambda: sig.dlsim((a, b, c, d, s["dt"]), u), 3)

    # H-infinity: ours and slycot interleaved, ROUNDS rounds (each side best-of-20 per
    # round), so that both see the same machine load; the best over all rounds for each
    # side, and the ratio of every round (on a shared machine they show the noise).
    s = bench["hinf_24"]
    sys24 = control.ss(*(np.array(s[k]) for k in "abcd"))
    rounds = int(os.environ.get("ROUNDS", "7"))
    ours = None
    t_norm = t_linf = float("inf")
    round_ratios = []
    for _ in range(rounds):
        o = json.loads(subprocess.check_output([exe, path, str(steps), "5"]).decode())
        if ours is None:
            ours = o
        else:
            for k in ("lsim_s", "hinf_s", "hinf_tol1e6_s"):
                ours[k] = min(ours[k], o[k])
        tn, h_norm = best_of(lambda: control.norm(sys24, "inf"), 20)
        tl, (h_linf, w_linf) = best_of(lambda: control.linfnorm(sys24, 1e-10), 20)
        t_norm, t_linf = min(t_norm, tn), min(t_linf, tl)
        round_ratios.append(tl / o["hinf_s"])

    res = {
        "dlsim_steps": steps,
        "ours_lsim_s": ours["lsim_s"],
        "scipy_dlsim_s": t_dlsim,
        "dlsim_speedup": t_dlsim / ours["lsim_s"],
        "ours_hinf_s_tol1e-10": ours["hinf_s"],
        "ours_hinf_s_tol1e-6": ours["hinf_tol1e6_s"],
        "control_norm_inf_s_tol1e-6": t_norm,
        "control_linfnorm_s_tol1e-10": t_linf,
        "hinf_speedup_vs_control_norm": t_norm / ours["hinf_s"],
        "hinf_speedup_same_tol_1e-6": t_norm / ours["hinf_tol1e6_s"],
        "hinf_speedup_same_tol_1e-10": t_linf / ours["hinf_s"],
        "ours_hinf": ours["hinf"],
        "slycot_hinf": float(h_linf),
        "hinf_rel_diff": abs(ours["hinf"] - h_linf) / h_linf,
        "hinf_rounds": rounds,
        "hinf_speedup_same_tol_1e-10_per_round": round_ratios,
        "ours_peak_hz": ours["peak_frequency_hz"],
        "slycot_peak_hz": float(w_linf) / (2 * np.pi),
    }
    print(f"dlsim 12x6x6, {steps} steps: ours {ours['lsim_s']*1e3:.2f} ms, "
          f"scipy.signal.dlsim {t_dlsim*1e3:.1f} ms -> {res['dlsim_speedup']:.0f}x (target >= 50x)")
    print(f"hinf 24x6x6: ours {ours['hinf_s']*1e3:.3f} ms (tol 1e-10), "
          f"{ours['hinf_tol1e6_s']*1e3:.3f} ms (tol 1e-6); control.norm(sys,'inf') "
          f"{t_norm*1e3:.3f} ms (tol 1e-6), control.linfnorm(tol 1e-10) {t_linf*1e3:.3f} ms")
    print(f"  ratios: vs control.norm {res['hinf_speedup_vs_control_norm']:.2f}x, "
          f"same tol 1e-6 {res['hinf_speedup_same_tol_1e-6']:.2f}x, "
          f"same tol 1e-10 {res['hinf_speedup_same_tol_1e-10']:.2f}x (target >= 1.5x); "
          f"per round at 1e-10: {', '.join(f'{r:.2f}' for r in round_ratios)}")
    print(f"  values: ours {ours['hinf']:.12g} at {ours['peak_frequency_hz']:.6g} Hz, "
          f"slycot {h_linf:.12g} at {res['slycot_peak_hz']:.6g} Hz (rel diff {res['hinf_rel_diff']:.1e})")
    with open(os.path.join(ROOT, "bench", "lti_vs_python.json"), "w") as fh:
        json.dump(res, fh, indent=2)


if __name__ == "__main__":
    main()
