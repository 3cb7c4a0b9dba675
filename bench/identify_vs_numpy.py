#!/usr/bin/env python3
"""flexhex identification vs numpy/pandas, side by side in one run (issue 3).

Times, on 262,144 x 12 data (the UW experiment size):
  1. library: flexhex SPDE (criterion bench `identify`, release) vs the same formula in numpy
     (Grams A^T A, B^T B, A^T B, then Chen 2001 eq. 3.11), both from data and from Grams;
  2. end to end (issue 14 sec. 1), on a %.10g and a %.17g file of 262,144 rows each:
     `flexhex identify --data FILE.csv --json` as a process on 2 threads and on 1
     (RAYON_NUM_THREADS=1), against pandas in process (imported, warm: pd.read_csv + the two
     Grams), pandas+numpy as a fresh process (read, Grams, SPDE, print JSON), numpy.loadtxt and
     pyarrow.csv (if installed) in process; with the file's memcpy and page-cache read speed
     and the load average before and after (the ratios are side by side in one run: each
     round runs every reader once, interleaved, and each reader keeps its best round).

Usage (one line; on a fresh machine it creates bench/.venv with numpy and pandas itself):
    python3 bench/identify_vs_numpy.py [--repeat 5] [--skip-cargo-bench]
With an existing environment that has numpy and pandas (e.g. /work/pyref/bin/python) it
uses that interpreter. Results go to stdout and bench/identify_vs_numpy.json.
"""
import benchvenv  # noqa: E402  (bench/ is on sys.path when run as a script)
import argparse
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def ensure_deps():
    benchvenv.ensure(['numpy', 'pandas'])  # pyarrow is optional


ensure_deps()
import numpy as np  # noqa: E402

SAMPLES = 262_144

SPDE_SCRIPT = r"""
import sys, json
import numpy as np, pandas as pd
df = pd.read_csv(sys.argv[1], comment="#")
A = df[["acc1","acc2","acc3","acc4","acc5","acc6"]].to_numpy()
B = df[["fb1","fb2","fb3","fb4","fb5","fb6"]].to_numpy()
P = A.T @ A; Q = B.T @ B
l, U = np.linalg.eigh(P); s = np.sqrt(l)
W = U * s
mu, V = np.linalg.eigh(W.T @ Q @ W)
Z = (U / s) @ V
X = (Z * np.sqrt(mu)) @ Z.T
print(json.dumps({"method": "spde", "estimate": X.tolist(), "samples": len(df)}))
"""


def spde_numpy(P, Q):
    """Chen 2001 eq. (3.11) from Grams."""
    l, U = np.linalg.eigh(P)
    s = np.sqrt(l)
    W = U * s
    mu, V = np.linalg.eigh(W.T @ Q @ W)
    Z = (U / s) @ V
    return (Z * np.sqrt(mu)) @ Z.T


def best(f, repeat, number=1):
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            f()
        ts.append((time.perf_counter() - t0) / number)
    return min(ts)


def cargo_bench():
    env = dict(os.environ)
    out = subprocess.run(
        ["cargo", "bench", "-p", "flexhex", "--bench", "identify", "--", "--output-format", "bencher"],
        cwd=ROOT, env=env, capture_output=True, text=True, check=True,
    ).stdout
    res = {}
    for m in re.finditer(r"test (\S+)\s+\.\.\. bench:\s+([\d,]+) ns/iter", out):
        res[m.group(1)] = int(m.group(2).replace(",", "")) * 1e-9
    return res


def best_cpu(f, repeat):
    """Least CPU seconds (user + system, this process's threads and its finished children) of
    one call: on a loaded machine it shows the work done, which wall time hides."""
    import resource
    ts = []
    for _ in range(repeat):
        c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        p0 = time.process_time()
        f()
        c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        ts.append(time.process_time() - p0 + (c1.ru_utime - c0.ru_utime)
                  + (c1.ru_stime - c0.ru_stime))
    return min(ts)


def grams_of(A, B):
    return A.T @ A, B.T @ B


def end_to_end(csv, exe, script, repeat):
    """Time every reader of one CSV file; ratios are other / flexhex."""
    import pandas as pd
    size = csv.stat().st_size
    mb = size / 1e6
    raw = csv.read_bytes()
    buf = np.frombuffer(raw, dtype=np.uint8)
    dst = np.empty_like(buf)
    t_memcpy = best(lambda: np.copyto(dst, buf), repeat, 5)
    t_read = best(lambda: csv.read_bytes(), repeat)
    acc = ["acc1", "acc2", "acc3", "acc4", "acc5", "acc6"]
    fb = ["fb1", "fb2", "fb3", "fb4", "fb5", "fb6"]

    def pandas_in_process():
        df = pd.read_csv(csv, comment="#")
        return grams_of(df[acc].to_numpy(), df[fb].to_numpy())

    def run_flexhex(threads):
        env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
        subprocess.run([str(exe), "identify", "--data", str(csv), "--json"], check=True,
                       capture_output=True, env=env)

    def run_pandas_process():
        subprocess.run([sys.executable, str(script), str(csv)], check=True, capture_output=True)

    run_flexhex(2)
    pandas_in_process()  # warm the page cache and pandas
    r = {"csv_mb": mb, "memcpy_s": t_memcpy, "memcpy_mb_s": mb / t_memcpy,
         "read_page_cache_s": t_read, "read_page_cache_mb_s": mb / t_read}
    # interleaved: each round runs every reader once (the machine's load moves the same way
    # for all of them), and each keeps its best round
    timed = [("flexhex_process_2_threads", lambda: run_flexhex(2)),
             ("flexhex_process_1_thread", lambda: run_flexhex(1)),
             ("pandas_in_process", pandas_in_process),
             ("pandas_process", run_pandas_process)]
    try:
        import pyarrow.csv as pacsv

        def pyarrow_in_process():
            tab = pacsv.read_csv(csv, read_options=pacsv.ReadOptions(skip_rows=1))
            return grams_of(np.column_stack([tab[c].to_numpy() for c in acc]),
                            np.column_stack([tab[c].to_numpy() for c in fb]))
        pyarrow_in_process()
        timed.append(("pyarrow_in_process", pyarrow_in_process))
    except ImportError:
        pass
    for _ in range(repeat):
        for name, f in timed:
            t0 = time.perf_counter()
            f()
            dt = time.perf_counter() - t0
            r[name + "_s"] = min(r.get(name + "_s", dt), dt)
    r["numpy_loadtxt_in_process_s"] = best(
        lambda: np.loadtxt(csv, delimiter=",", skiprows=2), 1)
    # CPU seconds (load-independent work; 2 threads spend more CPU than 1 for less wall time),
    # interleaved the same way
    for _ in range(repeat):
        for name, f in timed[:4]:
            c = best_cpu(f, 1)
            r["cpu_" + name + "_s"] = min(r.get("cpu_" + name + "_s", c), c)
    r["cpu_ratio_pandas_in_process_over_flexhex_1_thread"] = (
        r["cpu_pandas_in_process_s"] / r["cpu_flexhex_process_1_thread_s"])
    r["cpu_ratio_pandas_in_process_over_flexhex_2_threads"] = (
        r["cpu_pandas_in_process_s"] / r["cpu_flexhex_process_2_threads_s"])
    fx2 = r["flexhex_process_2_threads_s"]
    fx1 = r["flexhex_process_1_thread_s"]
    r["flexhex_mb_s_2_threads"] = mb / fx2
    r["flexhex_mb_s_1_thread"] = mb / fx1
    r["flexhex_2_threads_fraction_of_memcpy"] = t_memcpy / fx2
    r["flexhex_1_thread_fraction_of_memcpy"] = t_memcpy / fx1
    r["flexhex_cpu_mb_s_1_thread"] = mb / r["cpu_flexhex_process_1_thread_s"]
    for k in ["pandas_in_process_s", "pandas_process_s", "numpy_loadtxt_in_process_s",
              "pyarrow_in_process_s"]:
        if k in r:
            r["ratio_" + k[:-2] + "_over_flexhex_2_threads"] = r[k] / fx2
            r["ratio_" + k[:-2] + "_over_flexhex_1_thread"] = r[k] / fx1
    fx = json.loads(subprocess.run([str(exe), "identify", "--data", str(csv), "--json"],
                                   check=True, capture_output=True, text=True).stdout)
    pdj = json.loads(subprocess.run([sys.executable, str(script), str(csv)], check=True,
                                    capture_output=True, text=True).stdout)
    r["max_abs_estimate_difference"] = float(
        np.max(np.abs(np.array(fx["estimate"]) - np.array(pdj["estimate"]))))
    return r


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--skip-cargo-bench", action="store_true")
    args = ap.parse_args()

    rng = np.random.default_rng(1)
    A = rng.standard_normal((SAMPLES, 6))
    Mp = np.full((6, 6), 0.0)
    for i in range(6):
        for j in range(6):
            Mp[i, j] = 4.688 if i == j else 0.3 / (1.0 + i + j)
    B = A @ Mp + 0.01 * rng.standard_normal((SAMPLES, 6))
    D = np.hstack([B, A])  # one 262144 x 12 recording, as read from a file

    def np_from_data():
        a = D[:, 6:]
        b = D[:, :6]
        return spde_numpy(a.T @ a, b.T @ b)

    P, Q = A.T @ A, B.T @ B
    t_np_data = best(np_from_data, args.repeat, 3)
    t_np_grams = best(lambda: spde_numpy(P, Q), args.repeat, 2000)

    results = {"machine": {"platform": platform.platform(), "cpus": os.cpu_count(),
                           "python": sys.version.split()[0], "numpy": np.__version__}}
    results["numpy"] = {"spde_from_data_s": t_np_data, "spde_from_grams_s": t_np_grams}
    if not args.skip_cargo_bench:
        rs = cargo_bench()
        results["flexhex_criterion"] = rs
        t_rs_data = rs.get("identify/spde_from_data_262144x12")
        t_rs_grams = rs.get("identify/spde_from_grams_6x6")
        if t_rs_data and t_rs_grams:
            results["library_ratio_numpy_over_flexhex"] = {
                "from_data": t_np_data / t_rs_data,
                "from_grams": t_np_grams / t_rs_grams,
            }

    # end to end on CSV files, %.10g (what loggers and np.savetxt-like writers give) and %.17g
    subprocess.run(["cargo", "build", "--release", "-p", "flexhex-cli"], cwd=ROOT, check=True,
                   capture_output=True)
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    exe = target / "release" / "flexhex"
    results["load_before"] = os.getloadavg()
    results["end_to_end"] = {}
    with tempfile.TemporaryDirectory() as d:
        script = Path(d) / "spde_pandas.py"
        script.write_text(SPDE_SCRIPT)
        t = (np.arange(SAMPLES) / 5000.0)[:, None]
        for fmt in ["%.10g", "%.17g"]:
            csv = Path(d) / f"uw_{fmt[2:-1]}g.csv"
            with open(csv, "w") as fh:
                fh.write("# rate_hz=5000\n")
                fh.write("time,fb1,fb2,fb3,fb4,fb5,fb6,acc1,acc2,acc3,acc4,acc5,acc6\n")
                np.savetxt(fh, np.hstack([t, D]), delimiter=",", fmt=fmt)
            results["end_to_end"][fmt] = end_to_end(csv, exe, script, args.repeat)
    results["load_after"] = os.getloadavg()
    print(json.dumps(results, indent=2))
    (ROOT / "bench" / "identify_vs_numpy.json").write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
