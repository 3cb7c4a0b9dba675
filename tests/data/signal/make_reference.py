"""Reference values for flexhex's signal and frf modules, computed with scipy.

Run from the repository root (any Python 3 with numpy and scipy; the project uses
/work/pyref or `python3 -m venv .venv && .venv/bin/pip install numpy scipy`):

    python tests/data/signal/make_reference.py

Writes tests/data/signal/butter_sos.json and tests/data/signal/welch.json.
Input signals are generated here (numpy default_rng with fixed seeds) and stored in the
JSON so the Rust tests do not depend on numpy's generator.
"""
import json
import os

import numpy as np
import scipy
import scipy.signal as sig

HERE = os.path.dirname(os.path.abspath(__file__))


def dump(name, obj):
    with open(os.path.join(HERE, name), "w") as f:
        json.dump(obj, f, separators=(",", ":"))
        f.write("\n")


def butter_cases():
    cases = [
        (1, "lowpass", [80.0], 5000.0),
        (2, "lowpass", [80.0], 5000.0),
        (4, "lowpass", [80.0], 5000.0),
        (5, "lowpass", [80.0], 5000.0),
        (8, "lowpass", [80.0], 5000.0),
        (3, "lowpass", [1000.0], 5000.0),
        (6, "lowpass", [2000.0], 5000.0),
        (4, "highpass", [30.0], 5000.0),
        (3, "highpass", [300.0], 1000.0),
        (4, "bandpass", [20.0, 100.0], 5000.0),
        (3, "bandpass", [100.0, 400.0], 1000.0),
        (12, "lowpass", [80.0], 5000.0),
    ]
    rng = np.random.default_rng(20020101)
    x = rng.standard_normal(2000)
    out = []
    for order, kind, freqs, fs in cases:
        wn = freqs[0] if len(freqs) == 1 else freqs
        sos = sig.butter(order, wn, btype=kind, fs=fs, output="sos")
        y = sig.sosfilt(sos, x)
        out.append(
            {
                "order": order,
                "kind": kind,
                "freqs_hz": freqs,
                "rate_hz": fs,
                "sos": sos.tolist(),
                "sosfilt_output": y.tolist(),
            }
        )
    dump(
        "butter_sos.json",
        {
            "scipy_version": scipy.__version__,
            "sosfilt_input": x.tolist(),
            "cases": out,
        },
    )


def welch_cases():
    rng = np.random.default_rng(4)
    n = 5000
    fs = 1000.0
    e = rng.standard_normal((2, n))
    # x: low-passed noise plus a sine and an offset; y: x through an IIR plus noise
    b, a = sig.butter(2, 120.0, fs=fs)
    x = sig.lfilter(b, a, e[0]) + 0.3 * np.sin(2 * np.pi * 37.0 * np.arange(n) / fs) + 0.7
    b2, a2 = sig.cheby1(3, 1.0, 200.0, fs=fs)
    y = sig.lfilter(b2, a2, x) + 0.2 * e[1] - 0.4
    configs = [
        {"nperseg": 256, "noverlap": 128, "detrend": "constant"},
        {"nperseg": 256, "noverlap": 128, "detrend": False},
        {"nperseg": 255, "noverlap": 100, "detrend": "constant"},
        {"nperseg": 500, "noverlap": 0, "detrend": "constant"},
    ]
    out = []
    for c in configs:
        kw = dict(fs=fs, window="hann", nperseg=c["nperseg"], noverlap=c["noverlap"],
                  detrend=c["detrend"])
        f, pxx = sig.welch(x, **kw)
        _, pyy = sig.welch(y, **kw)
        _, pxy = sig.csd(x, y, **kw)
        _, cxy = sig.coherence(x, y, **kw)
        out.append(
            {
                "nperseg": c["nperseg"],
                "noverlap": c["noverlap"],
                "detrend_mean": c["detrend"] == "constant",
                "freq_hz": f.tolist(),
                "pxx": pxx.tolist(),
                "pyy": pyy.tolist(),
                "pxy_re": pxy.real.tolist(),
                "pxy_im": pxy.imag.tolist(),
                "cxy": cxy.tolist(),
            }
        )
    dump(
        "welch.json",
        {
            "scipy_version": scipy.__version__,
            "rate_hz": fs,
            "x": x.tolist(),
            "y": y.tolist(),
            "cases": out,
        },
    )


if __name__ == "__main__":
    butter_cases()
    welch_cases()
