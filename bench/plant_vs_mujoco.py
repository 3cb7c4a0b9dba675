"""The nonlinear plant of `flexhex simulate` against MuJoCo on the same `uw` hexapod, side by side.

Creates its own venv (bench/.venv-mujoco, with `mujoco`, numpy and scipy from PyPI) on first use.
Both simulators run the same model: payload a free rigid body (mass, inertia about the centre of
mass, from examples/uw.toml), six struts as MuJoCo spatial tendons between base and payload sites
with stiffness k (springlength = home length), damping b, armature = strut moving mass ms, a
motor (general actuator, gain 1) on each tendon; no gravity, no contacts, integrator RK4.
flexhex: `simulate --no-gravity --ideal-sensors --substeps N` (through the CLI, including CSV
read and write) and the library loop (`cargo run --release --example sim_timing`).

Accuracy: strut extensions dl over 2 s of 20 N RMS random forces at 5 kHz
(tests/data/sim_reference/excitation.csv) against the independent fine reference
(tests/data/sim_reference/reference.json: scipy DOP853 at rtol 1e-12), max |dl - dl_ref| / peak.
Speed: ms of wall time per simulated second on the same excitation tiled to TILE x 2 s, best of
REPS rounds that interleave CLI, library and MuJoCo; MuJoCo through `mujoco.rollout` (its C loop,
one thread) and through a Python mj_step loop (one run).
"Equal accuracy": MuJoCo's time interpolated (log-log) at flexhex's error. Writes
bench/plant_vs_mujoco.json.
"""
import json
import os
import subprocess
import sys
import time
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
VENV = os.path.join(HERE, ".venv-mujoco")
PKGS = ["numpy", "scipy", "mujoco"]


def ensure():
    try:
        import mujoco  # noqa: F401
        import numpy  # noqa: F401
        return
    except ImportError:
        pass
    if os.environ.get("FLEXHEX_MUJOCO_VENV"):
        sys.exit("bench/.venv-mujoco still lacks mujoco after pip install")
    py = os.path.join(VENV, "bin", "python")
    if not os.path.exists(py):
        print("creating bench/.venv-mujoco with " + " ".join(PKGS) + " ...", file=sys.stderr)
        subprocess.check_call([sys.executable, "-m", "venv", VENV])
    subprocess.check_call([py, "-m", "pip", "install", "--quiet"] + PKGS)
    os.environ["FLEXHEX_MUJOCO_VENV"] = "1"
    os.execv(py, [py] + sys.argv)


ensure()
import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from mujoco import rollout  # noqa: E402

SUBSTEPS = [1, 2, 4, 8]
TILE = int(os.environ.get("TILE", "10"))
REPS = int(os.environ.get("REPS", "3"))
DATA = os.path.join(ROOT, "tests", "data", "sim_reference")


def hexapod():
    with open(os.path.join(ROOT, "examples", "uw.toml"), "rb") as f:
        cfg = tomllib.load(f)
    h = dict(base=np.array(cfg["base"]["joints"]), top=np.array(cfg["payload"]["joints"]),
             mass=cfg["payload"]["mass"], com=np.array(cfg["payload"]["com"]),
             inertia=np.array(cfg["payload"]["inertia"]),
             ms=np.array(cfg["struts"]["moving_mass"]), k=np.array(cfg["struts"]["stiffness"]),
             b=np.array(cfg["struts"]["damping"]))
    h["l0"] = np.linalg.norm(h["top"] - h["base"], axis=1)
    return h


def mjcf(h, dt):
    f = lambda v: " ".join(repr(float(x)) for x in v)  # noqa: E731
    i = h["inertia"]
    sites_w = "".join(f'<site name="b{j}" pos="{f(h["base"][j])}"/>' for j in range(6))
    sites_p = "".join(f'<site name="p{j}" pos="{f(h["top"][j] - h["com"])}"/>' for j in range(6))
    tendons = "".join(
        f'<spatial name="s{j}" stiffness="{float(h["k"][j])!r}" damping="{float(h["b"][j])!r}" '
        f'armature="{float(h["ms"][j])!r}" springlength="{float(h["l0"][j])!r}">'
        f'<site site="b{j}"/><site site="p{j}"/></spatial>' for j in range(6))
    acts = "".join(f'<general tendon="s{j}" gainprm="1" biasprm="0 0 0"/>' for j in range(6))
    return f"""<mujoco model="uw">
  <option timestep="{dt!r}" gravity="0 0 0" integrator="RK4"><flag contact="disable"/></option>
  <worldbody>{sites_w}
    <body name="payload" pos="{f(h["com"])}">
      <freejoint/>
      <inertial pos="0 0 0" mass="{float(h["mass"])!r}"
        fullinertia="{f([i[0,0], i[1,1], i[2,2], i[0,1], i[0,2], i[1,2]])}"/>
      {sites_p}
    </body>
  </worldbody>
  <tendon>{tendons}</tendon>
  <actuator>{acts}</actuator>
</mujoco>"""


def strut_ext(h, qpos):
    """dl (n x 6) from qpos rows [x y z qw qx qy qz]."""
    p, q = qpos[:, 0:3], qpos[:, 3:7]
    q = q / np.linalg.norm(q, axis=1)[:, None]
    w, x, y, z = q.T
    R = np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], 1)
    r = h["top"] - h["com"]
    joints = p[:, None, :] + np.einsum("nij,sj->nsi", R, r)
    return np.linalg.norm(joints - h["base"][None], axis=2) - h["l0"][None]


def read_exc(path):
    rows = [l for l in open(path) if not l.startswith("#")][1:]
    a = np.array([[float(c) for c in l.split(",")] for l in rows])
    n = len(a)
    return float((n - 1) / (a[-1, 0] - a[0, 0])), a[:, 1:7]


def write_exc(path, fm, rate):
    with open(path, "w") as fh:
        fh.write("time,fm1,fm2,fm3,fm4,fm5,fm6\n")
        for k, row in enumerate(fm):
            fh.write(repr(float(k / rate)) + "," + ",".join(repr(float(x)) for x in row) + "\n")


def mujoco_run(h, fm, rate, sub, python_loop=False):
    """(seconds, dl at every sample) with timestep 1/(rate sub)."""
    m = mujoco.MjModel.from_xml_string(mjcf(h, 1.0 / (rate * sub)))
    d = mujoco.MjData(m)
    n = len(fm)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    s0 = np.zeros(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, s0, spec)
    if python_loop:
        qpos = np.empty((n, 7))
        t0 = time.perf_counter()
        for k in range(n):
            qpos[k] = d.qpos
            d.ctrl[:] = fm[k]
            for _ in range(sub):
                mujoco.mj_step(m, d)
        return time.perf_counter() - t0, strut_ext(h, qpos)
    ctrl = np.repeat(fm, sub, axis=0)[None]
    t0 = time.perf_counter()
    state, _ = rollout.rollout(m, d, s0[None], ctrl)
    el = time.perf_counter() - t0
    st = state[0]
    qpos = np.vstack([s0[1:8][None], st[sub - 1:-1:sub, 1:8]])  # state at t_k, k = 0..n-1
    return el, strut_ext(h, qpos)


def best(f, reps):
    out = None
    tbest = float("inf")
    for _ in range(reps):
        t, v = f()
        if t < tbest:
            tbest, out = t, v
    return tbest, out


def interp_time(err, curve):
    """MuJoCo's time at error `err`, log-log interpolation on its (error, time) curve."""
    e = np.log([c[0] for c in curve])
    t = np.log([c[1] for c in curve])
    order = np.argsort(e)
    e, t = e[order], t[order]
    le = np.log(err)
    j = int(np.clip(np.searchsorted(e, le), 1, len(e) - 1))
    w = (le - e[j - 1]) / (e[j] - e[j - 1])
    return float(np.exp(t[j - 1] + w * (t[j] - t[j - 1])))


def main():
    load0 = os.getloadavg()
    subprocess.check_call(["cargo", "build", "--release", "--quiet", "-p", "flexhex-cli",
                           "-p", "flexhex", "--bin", "flexhex", "--example", "sim_timing"], cwd=ROOT)
    cli = os.path.join(ROOT, "target", "release", "flexhex")
    lib = os.path.join(ROOT, "target", "release", "examples", "sim_timing")
    h = hexapod()
    ref = json.load(open(os.path.join(DATA, "reference.json")))
    idx = np.array(ref["index"])
    dl_ref = np.array(ref["signals"]["dl"])
    peak = np.max(np.abs(dl_ref))
    err = lambda dl: float(np.max(np.abs(dl[idx] - dl_ref)) / peak)  # noqa: E731
    exc2 = os.path.join(DATA, "excitation.csv")
    rate, fm2 = read_exc(exc2)
    fm_long = np.tile(fm2, (TILE, 1))
    seconds = len(fm_long) / rate
    tmp = os.path.join(HERE, ".plant_vs_mujoco")
    os.makedirs(tmp, exist_ok=True)
    exc_long = os.path.join(tmp, "excitation_long.csv")
    write_exc(exc_long, fm_long, rate)
    res = {"simulated_seconds": seconds, "rate_hz": rate, "reps": REPS,
           "mujoco": mujoco.__version__, "flexhex_cli": [], "flexhex_lib": [],
           "mujoco_rollout": [], "mujoco_python_loop": []}

    def cli_run(path, sub, out):
        args = [cli, "simulate", "--preset", "uw", "--excitation", path, "--no-gravity",
                "--ideal-sensors", "--substeps", str(sub), "--columns", "dl", "--out", out]
        t0 = time.perf_counter()
        subprocess.run(args, check=True, stdout=subprocess.DEVNULL)
        return time.perf_counter() - t0

    for sub in SUBSTEPS:
        # accuracy (2 s), through the CLI's CSV
        o = os.path.join(tmp, f"acc_{sub}.csv")
        cli_run(exc2, sub, o)
        rows = [l for l in open(o) if not l.startswith("#")][1:]
        dl = np.array([[float(c) for c in l.split(",")[1:7]] for l in rows])
        e_f = err(dl)
        _, dlm = mujoco_run(h, fm2, rate, sub)
        e_m = err(dlm)
        # interleaved rounds (CLI, library, MuJoCo), best of REPS each: a load that comes and
        # goes hits all three alike
        t_cli = t_lib = t_m = float("inf")
        lib_out = None
        for _ in range(REPS):
            t_cli = min(t_cli, cli_run(exc_long, sub, os.path.join(tmp, "long.csv")))
            lib_out = json.loads(subprocess.check_output([lib, exc_long, str(sub), "1"]))
            t_lib = min(t_lib, lib_out["seconds"])
            t_m = min(t_m, mujoco_run(h, fm_long, rate, sub)[0])
        e_lib = err(np.array(lib_out["dl"])[: len(fm2)])
        res["flexhex_cli"].append({"substeps": sub, "error": e_f, "ms_per_s": 1e3 * t_cli / seconds})
        res["flexhex_lib"].append({"substeps": sub, "error": e_lib, "ms_per_s": 1e3 * t_lib / seconds})
        res["mujoco_rollout"].append({"substeps": sub, "error": e_m, "ms_per_s": 1e3 * t_m / seconds})
        t_p, _ = best(lambda: mujoco_run(h, fm_long, rate, sub, python_loop=True), 1)
        res["mujoco_python_loop"].append({"substeps": sub, "error": e_m,
                                          "ms_per_s": 1e3 * t_p / seconds})
        print(f"substeps {sub}: error flexhex {e_f:.2e} (lib {e_lib:.2e}) mujoco {e_m:.2e}; "
              f"ms per simulated s: CLI {1e3 * t_cli / seconds:.2f}, lib {1e3 * t_lib / seconds:.2f}, "
              f"mujoco rollout {1e3 * t_m / seconds:.2f}, mujoco python loop {1e3 * t_p / seconds:.2f}",
              flush=True)
    curve = [(r["error"], r["ms_per_s"]) for r in res["mujoco_rollout"]]
    res["equal_accuracy"] = []
    for c, l in zip(res["flexhex_cli"], res["flexhex_lib"]):
        tm = interp_time(c["error"], curve)
        tml = interp_time(l["error"], curve)
        res["equal_accuracy"].append({"substeps": c["substeps"], "error": c["error"],
                                      "mujoco_ms_per_s": tm,
                                      "cli_speedup": tm / c["ms_per_s"],
                                      "lib_speedup": tml / l["ms_per_s"]})
        print(f"at error {c['error']:.2e} (flexhex {c['substeps']} substeps): MuJoCo {tm:.2f} ms/s; "
              f"CLI {tm / c['ms_per_s']:.1f}x, library {tml / l['ms_per_s']:.1f}x")
    res["load_before"] = load0
    res["load_after"] = os.getloadavg()
    res["cpus"] = os.cpu_count()
    print(f"load average before {load0[0]:.2f}, after {res['load_after'][0]:.2f} on {os.cpu_count()} CPUs")
    with open(os.path.join(HERE, "plant_vs_mujoco.json"), "w") as fh:
        json.dump(res, fh, indent=2)


if __name__ == "__main__":
    main()
