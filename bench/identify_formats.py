#!/usr/bin/env python3
"""`flexhex identify --data` vs pandas in process on the common float spellings (issue 14 sec. 1).

The 262,144 x 13 recording of bench/identify_vs_numpy.py written as `%.6g`, `%.10g`, `%.6f`,
`%.8e`, `%.10g` with every field in double quotes, and `%.10g` with CRLF line ends and a UTF-8
byte-order mark. For each file, interleaved round by round and best of `--repeat`: flexhex as a
process on 2 threads against pandas in process (imported and warm: `pd.read_csv` + the two
Grams, the same work as in identify_vs_numpy.py). The file is written, then synced to disk
before it is timed (so background writeback does not land in either measurement).

Usage (creates bench/.venv with numpy and pandas on first use):
    python3 bench/identify_formats.py [--repeat 7]
Results go to stdout and bench/identify_formats.json.
"""
import benchvenv  # noqa: E402  (bench/ is on sys.path when run as a script)
import argparse
import io
import json
import os
import subprocess
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
benchvenv.ensure(["numpy", "pandas"])
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

SAMPLES = 262_144
HEADER = "# rate_hz=5000\ntime,fb1,fb2,fb3,fb4,fb5,fb6,acc1,acc2,acc3,acc4,acc5,acc6\n"
ACC = [f"acc{i}" for i in range(1, 7)]
FB = [f"fb{i}" for i in range(1, 7)]
CASES = [
    ("%.6g", "%.6g", {}),
    ("%.10g", "%.10g", {}),
    ("%.6f", "%.6f", {}),
    ("%.8e", "%.8e", {}),
    ("%.10g quoted", "%.10g", {"quote": True}),
    ("%.10g CRLF + BOM", "%.10g", {"crlf": True, "bom": True}),
]


def recording():
    """The recording of identify_vs_numpy.py: time, fb1..6, acc1..6."""
    rng = np.random.default_rng(1)
    a = rng.standard_normal((SAMPLES, 6))
    mp = np.array([[4.688 if i == j else 0.3 / (1 + i + j) for j in range(6)] for i in range(6)])
    b = a @ mp + 0.01 * rng.standard_normal((SAMPLES, 6))
    return np.hstack([(np.arange(SAMPLES) / 5000.0)[:, None], b, a])


def write(path, data, fmt, quote=False, crlf=False, bom=False):
    buf = io.StringIO()
    np.savetxt(buf, data, delimiter=",", fmt=f'"{fmt}"' if quote else fmt)
    text = HEADER + buf.getvalue()
    if crlf:
        text = text.replace("\n", "\r\n")
    with open(path, "w", newline="", encoding="utf-8") as fh:
        fh.write(("\ufeff" if bom else "") + text)
        fh.flush()
        os.fsync(fh.fileno())


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    subprocess.run(["cargo", "build", "--release", "-p", "flexhex-cli"], cwd=ROOT, check=True,
                   capture_output=True)
    exe = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "release" / "flexhex"
    env = dict(os.environ, RAYON_NUM_THREADS="2")
    data = recording()
    results = {"load_before": os.getloadavg(), "formats": {}}
    with tempfile.TemporaryDirectory() as d:
        for name, fmt, kw in CASES:
            csv = Path(d) / "rec.csv"
            write(csv, data, fmt, **kw)

            def flexhex():
                subprocess.run([str(exe), "identify", "--data", str(csv), "--json"], check=True,
                               capture_output=True, env=env)

            def pandas_in_process():
                df = pd.read_csv(csv, comment="#", encoding="utf-8-sig")
                a, b = df[ACC].to_numpy(), df[FB].to_numpy()
                return a.T @ a, b.T @ b

            flexhex()
            pandas_in_process()
            best = {"flexhex": float("inf"), "pandas": float("inf")}
            for _ in range(args.repeat):
                for who, f in [("flexhex", flexhex), ("pandas", pandas_in_process)]:
                    t0 = time.perf_counter()
                    f()
                    best[who] = min(best[who], time.perf_counter() - t0)
            mb = csv.stat().st_size / 1e6
            r = {"csv_mb": mb, "flexhex_process_2_threads_s": best["flexhex"],
                 "pandas_in_process_s": best["pandas"],
                 "ratio_pandas_in_process_over_flexhex_2_threads": best["pandas"] / best["flexhex"],
                 "flexhex_mb_s_2_threads": mb / best["flexhex"]}
            results["formats"][name] = r
            print(f"{name:18s} {mb:5.1f} MB  flexhex {best['flexhex'] * 1e3:6.1f} ms "
                  f"({r['flexhex_mb_s_2_threads']:5.0f} MB/s)  pandas {best['pandas'] * 1e3:6.1f} ms"
                  f"  {r['ratio_pandas_in_process_over_flexhex_2_threads']:.2f}x", flush=True)
    results["load_after"] = os.getloadavg()
    print(f"load average before {results['load_before'][0]:.2f}, after "
          f"{results['load_after'][0]:.2f}")
    (ROOT / "bench" / "identify_formats.json").write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
