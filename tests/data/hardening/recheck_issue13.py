#!/usr/bin/env python3
"""Re-check every bullet of issue 13 against the release binary.

Usage: tests/data/hardening/recheck_issue13.py [target/release/flexhex]

Each case runs in a fresh directory with a 20 s timeout and a 4 GiB address-space limit and
must exit 0 or 2 (never 101, a signal or a hang); refusals must name the input (stderr
needles), results must hold no NaN/inf/null numbers, failed runs must leave no output.
Prints one line per case (PASS/FAIL) and exits 1 if any case failed.
"""
import json, os, resource, subprocess, sys, tempfile, time

BIN = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "target/release/flexhex")
MAX_U64, MAX_I64 = "18446744073709551615", "9223372036854775807"
results = []


def limit():
    resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))


def run(args, cwd, stderr=subprocess.PIPE, timeout=20):
    t0 = time.time()
    try:
        p = subprocess.run([BIN] + args, cwd=cwd, stdout=subprocess.PIPE, stderr=stderr,
                           timeout=timeout, preexec_fn=limit)
        return p.returncode, p.stdout.decode("utf-8", "replace"), \
            (p.stderr or b"").decode("utf-8", "replace"), time.time() - t0
    except subprocess.TimeoutExpired:
        return "timeout", "", "", time.time() - t0


def case(bullet, args, codes=(0, 2), needles=(), absent=(), left=(), cwd=None, check=None):
    d = cwd or tempfile.mkdtemp(prefix="recheck13-")
    code, out, err, dt = run(args, d)
    why = []
    if code not in codes:
        why.append(f"exit {code} (want {codes})")
    for n in needles:
        if n not in err:
            why.append(f"stderr lacks {n!r}")
    for a in absent:
        if a in err or a in out:
            why.append(f"output has {a!r}")
    for f in left:
        if os.path.exists(os.path.join(d, f)):
            why.append(f"left {f}")
    if code == 0 and out.strip().startswith("{"):
        # nulls are allowed only for keys that are absent by design (an option not given)
        doc = json.loads(out)
        stack = [("", doc)]
        while stack:
            k, v = stack.pop()
            if isinstance(v, dict):
                stack += list(v.items())
            elif isinstance(v, list):
                stack += [(k, x) for x in v]
            elif v is None and k not in ("dt", "linf", "about_p"):
                why.append(f"null at key {k!r}")
            elif isinstance(v, str) and v.lower() in ("nan", "inf", "-inf", "infinity"):
                why.append(f"non-finite string at key {k!r}")
    if check and not why:
        w = check(d, code, out, err)
        if w:
            why.append(w)
    results.append((bullet, not why, dt, "; ".join(why) or err.strip().splitlines()[-1:] or ""))
    return d


def write(d, name, text):
    p = os.path.join(d, name)
    with open(p, "wb" if isinstance(text, bytes) else "w") as f:
        f.write(text)
    return p


def sys_json(a, b, c, d=None):
    return json.dumps({"a": a, "b": b, "c": c, **({"d": d} if d is not None else {})})


def main():
    w = tempfile.mkdtemp(prefix="recheck13-")
    # a valid dataset for the reader cases
    assert run(["excite", "--samples", "4096", "--out", "exc.csv"], w)[0] == 0
    assert run(["simulate", "--excitation", "exc.csv", "--out", "data.csv"], w)[0] == 0
    data = open(os.path.join(w, "data.csv")).read().splitlines()

    # -- panics (exit 101) --------------------------------------------------------------
    case("panic: excite --samples u64::MAX", ["excite", "--samples", MAX_U64, "--out", "e.csv"],
         codes=(2,), needles=("--samples",), left=("e.csv",))
    case("panic: calibrate --samples u64::MAX", ["calibrate", "--samples", MAX_U64, "--out", "c"],
         codes=(2,), needles=("--samples",), left=("c",))
    for t in ("chen2001-fig3.2", "chen2001-fig3.3"):
        case(f"panic: reproduce {t} --experiments u64::MAX",
             ["reproduce", t, "--experiments", MAX_U64, "--out", "r"], codes=(2,),
             needles=("--experiments",), left=("r",))
    d = tempfile.mkdtemp(prefix="recheck13-")
    ex = open(os.path.join(os.path.dirname(__file__), "..", "control", "design_example.toml")).read()
    write(d, "g.toml", ex.replace("points = 4000", f"points = {MAX_I64}", 1))
    case("panic: control [grid] points = i64::MAX", ["control", "--design", "g.toml"], codes=(2,),
         needles=("points",), cwd=d)
    d = tempfile.mkdtemp(prefix="recheck13-")
    write(d, "s.json", sys_json([[-1e155, 0], [0, -2e155]], [[1e155, 1e155], [0, 1e155]],
                                [[1e155, 0], [1e155, 1e155]]))
    case("panic: lti norm 2-input near 1e155", ["lti", "norm", "--system", "s.json", "--json"],
         cwd=d)
    # -- aborts on sizes ------------------------------------------------------------------
    case("abort: excite --samples 1e12", ["excite", "--samples", "1000000000000", "--out", "e.csv"],
         codes=(2,), needles=("--samples", "GB"), left=("e.csv",))
    case("abort: reproduce fig3.3 --experiments 1e12",
         ["reproduce", "chen2001-fig3.3", "--experiments", "1000000000000", "--out", "r"],
         codes=(2,), needles=("--experiments",), left=("r",))
    case("abort: excite --seconds 200000", ["excite", "--seconds", "200000", "--out", "e.csv"],
         codes=(2,), needles=("--seconds",), left=("e.csv",))
    case("abort: calibrate --samples 1e9", ["calibrate", "--samples", "1000000000", "--out", "c"],
         codes=(2,), needles=("--samples", "GB"), left=("c",))
    # -- hangs ----------------------------------------------------------------------------
    case("hang: excite --rate 1e308", ["excite", "--rate", "1e308", "--samples", "100", "--out", "e.csv"],
         needles=("--rate",), codes=(2,), left=("e.csv",))
    case("hang: excite --cutoff 1e-300", ["excite", "--cutoff", "1e-300", "--samples", "100", "--out", "e.csv"],
         codes=(2,), needles=("--cutoff",), left=("e.csv",))
    case("hang: excite --cutoff 0.001 (100 samples, < 20 s)",
         ["excite", "--cutoff", "0.001", "--samples", "100", "--out", "e.csv"])
    case("hang: decouple --method svd --svd-freq 1e154",
         ["decouple", "--method", "svd", "--svd-freq", "1e154", "--json"], codes=(2,),
         needles=("1e154",))
    d = tempfile.mkdtemp(prefix="recheck13-")
    write(d, "g.toml", ex.replace("points = 4000", "points = 100000000", 1))
    case("hang: control points = 1e8", ["control", "--design", "g.toml"], codes=(2,),
         needles=("points",), cwd=d)
    # -- exit 0 with wrong or non-finite numbers -------------------------------------------
    d = tempfile.mkdtemp(prefix="recheck13-")
    s = 1e160
    write(d, "s.json", sys_json([[-1.0, 0.0], [0.0, -2.0]], [[s], [s]], [[1.0, 1.0]]))

    def hinf(d, code, out, err):
        if code != 0:
            return None
        v = json.loads(out)
        h = v.get("hinf")
        # G(s) = 1e160 (1/(s+1) + 1/(s+2)): H-inf at w = 0 is 1.5e160
        if h is None or abs(h / 1.5e160 - 1) > 1e-6:
            return f"hinf {h}, want 1.5e160"
        # H2 = 1e160 sqrt(1/2 + 2/3 + 1/4) (the Gramian of diag(-1, -2), b = [1, 1])
        if v.get("h2") is None or abs(v["h2"] / (1e160 * (1 / 2 + 2 / 3 + 1 / 4) ** 0.5) - 1) > 1e-6:
            return f"h2 {v.get('h2')}, want 1.1902e160"
        return None
    case("wrong: lti norm of a 1e160-scaled system", ["lti", "norm", "--system", "s.json", "--json"],
         cwd=d, check=hinf)
    case("wrong: excite --rms 1e308", ["excite", "--rms", "1e308", "--samples", "1000", "--out", "e.csv"],
         codes=(2,), needles=("--rms",), left=("e.csv",))
    case("wrong: model --about 1e160,0,0", ["model", "--about", "1e160,0,0", "--json"], codes=(2,),
         needles=("--about",), absent=("NaN", "inf"))
    d = tempfile.mkdtemp(prefix="recheck13-")
    run(["model", "--save-config", "uw.toml"], d)
    uw = open(os.path.join(d, "uw.toml")).read()
    write(d, "m.toml", uw.replace("moving_mass = [", "moving_mass = [1e300, ", 1).replace(
        "[1e300, 0.4706, ", "[1e300, ", 1))
    case("wrong: strut mass 1e300", ["decouple", "--method", "congruence", "--config", "m.toml", "--json"],
         cwd=d, codes=(2,), needles=("moving_mass",), absent=("NaN",))
    dd = tempfile.mkdtemp(prefix="recheck13-")
    hdr = "time,fb1,fb2,fb3,fb4,fb5,fb6,acc1,acc2,acc3,acc4,acc5,acc6"
    rows = [hdr] + [f"{k * 5e-324:e}," + ",".join(str((k * 7 + i * 3) % 11) for i in range(12))
                    for k in range(64)]
    write(dd, "t.csv", "\n".join(rows) + "\n")
    case("wrong: 5e-324 s time step", ["frf", "--data", "t.csv", "--out", "f.json"], cwd=dd,
         codes=(2,), needles=("time",), absent=("inf Hz",), left=("f.json",))
    # -- outputs not all-or-nothing -------------------------------------------------------
    d = tempfile.mkdtemp(prefix="recheck13-")
    write(d, "data.csv", "\n".join(data) + "\n")
    write(d, "file", "x")
    case("outputs: frf leaves no JSON when the plot fails",
         ["frf", "--data", "data.csv", "--out", "f.json", "--plot", "file/p.svg"], cwd=d,
         codes=(2, 1), left=("f.json",))
    d = tempfile.mkdtemp(prefix="recheck13-")
    write(d, "out.json.tmp-999999999", "stale")
    case("outputs: stale *.tmp-PID of a dead process cleaned", ["model", "--out", "out.json"], cwd=d,
         codes=(0,), left=("out.json.tmp-999999999",))
    # -- messages that blame the wrong thing ------------------------------------------------
    d2 = tempfile.mkdtemp(prefix="recheck13-")
    write(d2, "k.toml", uw.replace("stiffness = [100000.0", "stiffness = [1e308", 1))
    case("blame: stiffness 1e308", ["model", "--config", "k.toml", "--json"], cwd=d2, codes=(2,),
         needles=("stiffness",), absent=("--about",))
    j = uw.index("[", uw.index("[", uw.index("joints", uw.index("[payload]"))) + 1)
    write(d2, "pj.toml", uw[:j + 1] + "1e300" + uw[uw.index(",", j):])
    case("blame: payload joint at 1e300", ["model", "--config", "pj.toml"], cwd=d2, codes=(2,),
         needles=("payload.joints",), absent=("base joints", "000000000000"))
    assert data[0].startswith("# rate_hz") and data[1].startswith("time,")
    lines = [l.encode() for l in data[:20]]
    lines[9] += b"\xff"
    write(d2, "u.csv", b"\n".join(lines) + b"\n")
    case("blame: non-UTF-8 byte on line 10", ["identify", "--data", "u.csv", "--json"],
         cwd=d2, codes=(2,), needles=("line 10",))
    dec = {"input_transform": [[1e308 if i == j else 0 for j in range(6)] for i in range(6)],
           "output_transform": [[1e308 if i == j else 0 for j in range(6)] for i in range(6)]}
    write(d2, "dec.json", json.dumps(dec))
    write(d2, "data.csv", "\n".join(data) + "\n")
    case("blame: 1e308 decoupler", ["frf", "--data", "data.csv", "--decoupler", "dec.json", "--out", "f.json"],
         cwd=d2, needles=("decoupler",), codes=(2,), left=("f.json",))
    big = data[:2] + [",".join(c if k == 0 else "1e308" for k, c in enumerate(r.split(",")))
                      for r in data[2:200]]
    write(d2, "big.csv", "\n".join(big) + "\n")
    case("blame: constant 1e308 data named in short form", ["identify", "--data", "big.csv", "--json"],
         cwd=d2, codes=(2,), needles=("(1e308)",), absent=("rank deficient", "000000000000"))
    big = data[:2] + [",".join(c if k == 0 else repr(float(c) * 1e307) for k, c in enumerate(r.split(",")))
                      for r in data[2:]]
    write(d2, "big2.csv", "\n".join(big) + "\n")
    case("blame: 1e307-scaled data is a Gram overflow, not 'rank deficient'",
         ["identify", "--data", "big2.csv", "--json"], cwd=d2, codes=(2,), needles=("overflows",),
         absent=("rank deficient",))
    case("blame: floats in short form (payload.mass = -1e300)", ["model", "--config", "neg.toml"],
         cwd=(lambda: (write(d2, "neg.toml", uw.replace("mass = ", "mass = -1e300 #", 1)), d2)[1])(),
         codes=(2,), needles=("-1e300",), absent=("000000000000",))
    case("blame: 4 * nperseg does not wrap", ["frf", "--data", "data.csv", "--nperseg", "4611686018427387904",
                                              "--out", "f.json"],
         cwd=d2, codes=(2,), needles=("--nperseg",), left=("f.json",))
    hdr_npy = b"{'descr': '<f8', 'fortran_order': False, 'shape': (4611686018427387904, 12), }"
    hdr_npy += b" " * (118 - len(hdr_npy)) + b"\n"
    write(d2, "w.npy", b"\x93NUMPY\x01\x00" + len(hdr_npy).to_bytes(2, "little") + hdr_npy + b"\0" * 96)
    cols = ",".join([f"fb{i}" for i in range(1, 7)] + [f"acc{i}" for i in range(1, 7)])
    case("blame: NPY size check does not wrap", ["identify", "--data", "w.npy", "--columns", cols,
                                                 "--rate", "1000", "--json"],
         cwd=d2, codes=(2,), needles=("w.npy",))
    # -- slow paths / wide files ------------------------------------------------------------
    names = ["time"] + [f"x{k}" for k in range(50000)]
    write(d2, "wide.csv", ",".join(names) + "\n" + ",".join(["0"] * 50001) + "\n")
    t0 = time.time()
    case("slow: 50,000-column header (< 2 s)", ["identify", "--data", "wide.csv", "--json"], cwd=d2,
         codes=(2,), check=lambda *_: None if time.time() - t0 < 2 else f"{time.time() - t0:.1f} s")
    # -- readers disagree -------------------------------------------------------------------
    exc = open(os.path.join(w, "exc.csv")).read()
    write(d2, "bom-exc.csv", "\ufeff" + exc)
    case("readers: excitation with a UTF-8 BOM", ["simulate", "--excitation", "bom-exc.csv", "--out", "s.csv"],
         cwd=d2, codes=(0,))
    write(d2, "bom-rate.csv", "\ufeff" + "\n".join(data) + "\n")
    case("readers: BOM before # rate_hz keeps the rate", ["identify", "--data", "bom-rate.csv", "--json"],
         cwd=d2, codes=(0,))
    q = data[:2] + ['"' + r.replace(",", '","') + '"' for r in data[2:]]
    write(d2, "q.csv", "\n".join(q) + "\n")
    case("readers: quoted numbers in a dataset", ["identify", "--data", "q.csv", "--json"], cwd=d2,
         codes=(0, 2))
    # -- broken stderr ------------------------------------------------------------------------
    for args, want in ((["model", "--config", "no-such.toml"], 2), (["mvs", "modes"], 0)):
        p = subprocess.Popen([BIN] + args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        p.stderr.close()
        code = p.wait(timeout=20)
        results.append((f"stderr: broken stderr keeps exit {want} ({args[0]})", code == want, 0,
                        f"exit {code}"))
    # -- footguns -----------------------------------------------------------------------------
    case("footgun: identify --data X --out X", ["identify", "--data", "data.csv", "--out", "data.csv"],
         cwd=d2, codes=(2,), needles=("same file",),
         check=lambda d, *_: None if open(os.path.join(d, "data.csv")).read().startswith(data[0][:5])
         else "dataset overwritten")
    case("footgun: --out no/such/dir/f says so", ["model", "--out", "no/such/dir/m.json"], cwd=d2,
         codes=(0,), needles=("created directory",))
    case("footgun: frf --plot p.png", ["frf", "--data", "data.csv", "--out", "f2.json", "--plot", "p.png"],
         cwd=d2, codes=(2,), needles=("--plot",), left=("p.png", "f2.json"))

    bad = 0
    for name, ok, dt, why in results:
        bad += not ok
        msg = why if isinstance(why, str) else " ".join(why)
        print(f"{'PASS' if ok else 'FAIL'}  {dt:5.1f} s  {name}  -- {msg[:150]}")
    print(f"{len(results) - bad}/{len(results)} pass")
    sys.exit(1 if bad else 0)


main()
