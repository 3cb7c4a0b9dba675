"""Independent transmissibility / compliance / PSD references for flexhex's analysis verbs.

Inputs (made once with the flexhex binary, stored here):
  * `model_uw_about.json`: `flexhex model --preset uw --about 0.01,-0.02,0.05 --json`
    (Mp, Mq, K, B and the Jacobian J_o about the point o);
  * `loops_uw.json`: the IFF and DVF gains and IFF leak chosen by
    `flexhex transmissibility --loop iff|dvf` (the `loop` of their summaries).
The FRFs are computed here from the second-order form alone (no state space):
  Z(s) = Mp s^2 + B s + K (open), Mp s^2 + (B s + K)/(1 + g/(s + w_i)) (IFF on the strut
  force sensors f_b = f_m - K l - B l'), Mp s^2 + (B + g I) s + K (DVF, f_m = -g l');
  compliance    C_o = J_o^-1 Z^-1 J_o^-T;
  transmissibility T_o = J_o^-1 (s^2 Z^-1 (Mq - Mp) + I) J_o
on the grid exp(linspace(ln f_min, ln f_max, N)) Hz, with sigma_max and the Frobenius norm.

PSD: `scipy.signal.welch` (hann, nperseg 256, 50 % overlap, detrend constant, density) of
the two signals in `psd_signal.csv` (made by this script, seed 7, 5 kHz, 8192 samples; fb1 and acc1 are checked, the other channels are small filler noise),
with the cumulative power sum(P df) and its square root.

Writes `reference.json`. Run: python3 -m venv /tmp/v && /tmp/v/bin/pip install numpy scipy &&
/tmp/v/bin/python make_reference.py
"""
import json
import os

import numpy as np
import scipy.signal

HERE = os.path.dirname(os.path.abspath(__file__))
F_MIN, F_MAX, N = 0.05, 2000.0, 60


def frfs(m, loop, kind, freq):
    mp, mq = np.array(m["mass_matrix"]), np.array(m["mq"])
    k, b = np.array(m["stiffness"]), np.array(m["damping"])
    jo = np.array(m["jacobian"])
    joi = np.linalg.inv(jo)
    out = []
    for f in freq:
        s = 2j * np.pi * f
        if loop is None:
            z = mp * s**2 + b * s + k
        elif loop["kind"] == "iff":
            kk = loop["gain"] / (s + loop["leak_rad_s"])
            z = mp * s**2 + (b * s + k) / (1 + kk)
        else:
            z = mp * s**2 + (b + loop["gain"] * np.eye(6)) * s + k
        zi = np.linalg.inv(z)
        if kind == "compliance":
            h = joi @ zi @ joi.T
        else:
            h = joi @ (s**2 * zi @ (mq - mp) + np.eye(6)) @ jo
        out.append(h)
    return out


def main():
    m = json.load(open(os.path.join(HERE, "model_uw_about.json")))
    loops = json.load(open(os.path.join(HERE, "loops_uw.json")))
    freq = np.exp(np.linspace(np.log(F_MIN), np.log(F_MAX), N))
    ref = {"f_min_hz": F_MIN, "f_max_hz": F_MAX, "points": N, "about_p": m["about_p"],
           "freq_hz": freq.tolist(), "static_compliance": m["compliance"], "cases": {}}
    for loop_name, loop in [("open", None), ("iff", loops["iff"]), ("dvf", loops["dvf"])]:
        for kind in ["transmissibility", "compliance"]:
            h = frfs(m, loop, kind, freq)
            ref["cases"][f"{kind}_{loop_name}"] = {
                "re": [x.real.tolist() for x in h],
                "im": [x.imag.tolist() for x in h],
                "sigma_max": [float(np.linalg.svd(x, compute_uv=False)[0]) for x in h],
                "frobenius": [float(np.linalg.norm(x)) for x in h],
            }
    # PSD
    rng = np.random.default_rng(7)
    fs, n = 5000.0, 8192
    t = np.arange(n) / fs
    x1 = 0.3 * rng.standard_normal(n) + 0.05 * np.sin(2 * np.pi * 120.0 * t)
    x2 = np.convolve(rng.standard_normal(n), np.ones(8) / 8, mode="same") * 2.0 + 1.5
    # the other ten channels: small independent noise (the dataset reader rejects constant channels)
    fill = 0.01 * rng.standard_normal((10, n))
    csv = os.path.join(HERE, "psd_signal.csv")
    with open(csv, "w") as fh:
        fh.write("time," + ",".join(f"fb{i}" for i in range(1, 7)) + "," + ",".join(f"acc{i}" for i in range(1, 7)) + "\n")
        for k in range(n):
            row = [t[k], x1[k]] + list(fill[:5, k]) + [x2[k]] + list(fill[5:, k])
            fh.write(",".join(repr(float(v)) for v in row) + "\n")
    psd = {}
    for name, x in [("fb1", x1), ("acc1", x2)]:
        f, p = scipy.signal.welch(x, fs=fs, window="hann", nperseg=256, noverlap=128,
                                  detrend="constant", scaling="density")
        cps = np.cumsum(p) * (fs / 256)
        psd[name] = {"asd": np.sqrt(p).tolist(), "cps": cps.tolist(), "cas": np.sqrt(cps).tolist(),
                     "variance": float(np.var(x))}
    ref["psd"] = {"rate_hz": fs, "nperseg": 256, "freq_hz": f.tolist(), "channels": psd}
    with open(os.path.join(HERE, "reference.json"), "w") as fh:
        json.dump(ref, fh)


if __name__ == "__main__":
    main()
