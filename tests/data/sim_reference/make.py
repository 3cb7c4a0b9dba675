"""Independent rigid-body reference for `flexhex simulate --no-gravity --ideal-sensors` on `uw`.

Writes, next to this script:
  excitation.csv  2 s of band-limited random motor forces at 5 kHz (time,fm1..fm6; 4 significant
                  digits, so both sides read exactly the same doubles), the input of the test;
  reference.json  the hexapod parameters used, versions, and the true signals at every
                  DECIMATE-th sample: fb, acc, dl, ld, pose (x,y,z,qw,qx,qy,qz), twist
                  (vx,vy,vz,wx,wy,wz), acc_home.

The model is written from the physics, not from the Rust code, and in other coordinates
(body-frame angular velocity, scalar-first quaternion, Euler's equations in the body frame):
  payload: rigid body, mass m, inertia I (about the centre of mass, body axes);
  strut i: spring k, damper b and motor force fm along the joint-to-joint line
           u_i = (p_i - q_i) / l_i, force on the payload f_i = fm_i - k (l_i - l0_i) - b l_i'
           (no gravity, so the relaxed length is the home length);
  strut moving mass ms: a point mass at the payload joint moving along u_i only (axial
           velocity w_i = u_i . p_i'); the payload supplies the axial force ms w_i' through
           the joint, w_i' = u_i . p_i'' + u_i' . p_i'  (base fixed, u_i' = (p_i' - u_i l_i') / l_i).
  Newton:  m a = sum_i (f_i - ms w_i') u_i
  Euler:   I al + om x I om = sum_i r_i x R^T (f_i - ms w_i') u_i   (body frame, r_i body offset)
Each sample period the force is held (zero-order hold) and the state is integrated with
scipy solve_ivp(DOP853, rtol=1e-12, atol=1e-15 scaled), restarted at every sample.
The outputs at sample k are formed from the state at t_k and the force of sample k
(flexhex's timing convention: y[k] from x[k], u[k]).

Run: python3 -m venv /tmp/simref && /tmp/simref/bin/pip install numpy scipy &&
     /tmp/simref/bin/python tests/data/sim_reference/make.py      (about a minute)
"""
import json
import os
import sys
import tomllib

import numpy as np
import scipy
from scipy.integrate import solve_ivp
from scipy.signal import butter, sosfilt

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
RATE = 5000.0
SECONDS = 2.0
DECIMATE = 50
SEED = 20261217

# ---- the uw hexapod, from the repository's TOML (joints in {B} at home, home attitude = {B})
with open(os.path.join(ROOT, "examples", "uw.toml"), "rb") as f:
    cfg = tomllib.load(f)
base = np.array(cfg["base"]["joints"], float)
pj_b = np.array(cfg["payload"]["joints"], float)
mass = float(cfg["payload"]["mass"])
com = np.array(cfg["payload"]["com"], float)
inertia = np.array(cfg["payload"]["inertia"], float)
ms = np.array(cfg["struts"]["moving_mass"], float)
k = np.array(cfg["struts"]["stiffness"], float)
b = np.array(cfg["struts"]["damping"], float)
assert "joints" not in cfg["struts"] and "flexure" not in cfg, "ideal joints expected"
r_body = pj_b - com  # joint offsets in {P} (home attitude is the identity)
l0 = np.linalg.norm(pj_b - base, axis=1)


def rot(q):
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def kin(s):
    """Joint positions, velocities, strut lengths, directions, rates."""
    c, q, v, om = s[0:3], s[3:7], s[7:10], s[10:13]
    R = rot(q)
    r_w = r_body @ R.T                      # offsets in world
    p = c + r_w
    pd = v + np.cross(om, r_body) @ R.T     # v + R (om x r)
    d = p - base
    l = np.linalg.norm(d, axis=1)
    u = d / l[:, None]
    ld = np.einsum("ij,ij->i", u, pd)
    ud = (pd - u * ld[:, None]) / l[:, None]
    return R, r_w, p, pd, l, u, ld, ud


def accel(s, fm):
    """[a (world), al (body)] and the per-strut signals."""
    om = s[10:13]
    R, r_w, p, pd, l, u, ld, ud = kin(s)
    f = fm - k * (l - l0) - b * ld
    u_b = u @ R                             # R^T u_i, rows
    cen_b = np.cross(om, np.cross(om, r_body))   # body-frame centripetal of each joint
    cen_w = cen_b @ R.T
    # w_i' = u.a + (r_i x u_b,i).al + u.cen_w + ud.pd
    g = np.einsum("ij,ij->i", u, cen_w) + np.einsum("ij,ij->i", ud, pd)
    rxu = np.cross(r_body, u_b)
    A = np.zeros((6, 6))
    rhs = np.zeros(6)
    A[0:3, 0:3] = mass * np.eye(3)
    A[3:6, 3:6] = inertia
    # move the ms w_i' terms to the left
    for i in range(6):
        row = np.concatenate([u[i], rxu[i]])
        A[0:3, :] += ms[i] * np.outer(u[i], row)
        A[3:6, :] += ms[i] * np.outer(rxu[i], row)
        rhs[0:3] += (f[i] - ms[i] * g[i]) * u[i]
        rhs[3:6] += (f[i] - ms[i] * g[i]) * rxu[i]
    rhs[3:6] -= np.cross(om, inertia @ om)
    x = np.linalg.solve(A, rhs)
    return x[0:3], x[3:6], (R, r_w, p, pd, l, u, ld, ud, f, cen_w)


def deriv(_t, s, fm):
    a, al, _ = accel(s, fm)
    q, om = s[3:7], s[10:13]
    w, x, y, z = q
    ox, oy, oz = om
    qd = 0.5 * np.array([           # q (x) (0, om), om in the body frame
        -x * ox - y * oy - z * oz,
        w * ox + y * oz - z * oy,
        w * oy + z * ox - x * oz,
        w * oz + x * oy - y * ox,
    ])
    return np.concatenate([s[7:10], qd, a, al])


def outputs(s, fm):
    a, al, (R, r_w, p, pd, l, u, ld, ud, f, cen_w) = accel(s, fm)
    pdd = a + np.cross(R @ al, r_w) + cen_w
    acc = np.einsum("ij,ij->i", u, pdd)
    u0 = (pj_b - base) / l0[:, None]
    acc_home = np.einsum("ij,ij->i", u0, pdd)
    q = s[3:7] / np.linalg.norm(s[3:7])
    if q[0] < 0:
        q = -q
    pose = np.concatenate([s[0:3] - com, q])
    twist = np.concatenate([s[7:10], R @ s[10:13]])
    return dict(fb=f, acc=acc, dl=l - l0, ld=ld, pose=pose, twist=twist, acc_home=acc_home)


def main():
    n = int(round(SECONDS * RATE))
    rng = np.random.default_rng(SEED)
    sos = butter(4, 150.0, fs=RATE, output="sos")
    w = sosfilt(sos, rng.standard_normal((n + 2000, 6)), axis=0)[2000:]
    w *= 20.0 / np.sqrt(np.mean(w * w))          # 20 N RMS per strut
    fm_txt = [[f"{x:.4g}" for x in row] for row in w]
    t_txt = [repr(kk / RATE) for kk in range(n)]
    with open(os.path.join(HERE, "excitation.csv"), "w") as fh:
        fh.write("time,fm1,fm2,fm3,fm4,fm5,fm6\n")
        for kk in range(n):
            fh.write(t_txt[kk] + "," + ",".join(fm_txt[kk]) + "\n")
    # what the reader does: parse, rate from the time column
    fm = np.array([[float(x) for x in row] for row in fm_txt])
    t = np.array([float(x) for x in t_txt])
    rate = (n - 1) / (t[-1] - t[0])
    dt = 1.0 / rate
    s = np.zeros(13)
    s[0:3] = com
    s[3] = 1.0
    scale = np.array([1e-3] * 3 + [1.0] * 4 + [1e-2] * 3 + [1e-1] * 3)
    rows = {key: [] for key in ["fb", "acc", "dl", "ld", "pose", "twist", "acc_home"]}
    idx = []
    for kk in range(n):
        if kk % DECIMATE == 0:
            o = outputs(s, fm[kk])
            idx.append(kk)
            for key in rows:
                rows[key].append([float(x) for x in o[key]])
        sol = solve_ivp(deriv, (0.0, dt), s, method="DOP853", rtol=1e-12, atol=1e-15 * scale,
                        args=(fm[kk],))
        if not sol.success:
            sys.exit(f"solve_ivp failed at sample {kk}: {sol.message}")
        s = sol.y[:, -1].copy()
        s[3:7] /= np.linalg.norm(s[3:7])
    out = {
        "about": "tests/data/sim_reference/make.py: Newton-Euler rigid payload + axial strut "
                 "masses, springs/dampers along the joint-to-joint line, ZOH force, "
                 "solve_ivp DOP853 rtol 1e-12, no gravity, ideal sensors",
        "versions": {"python": sys.version.split()[0], "numpy": np.__version__,
                     "scipy": scipy.__version__},
        "rate_hz": rate,
        "samples": n,
        "decimate": DECIMATE,
        "index": idx,
        "hexapod": {"base_b": base.tolist(), "payload_b": pj_b.tolist(), "mass": mass,
                    "com_b": com.tolist(), "inertia": inertia.tolist(), "moving_mass": ms.tolist(),
                    "stiffness": k.tolist(), "damping": b.tolist()},
        "columns": {
            "fb": [f"fb{i}" for i in range(1, 7)], "acc": [f"acc{i}" for i in range(1, 7)],
            "dl": [f"dl{i}" for i in range(1, 7)], "ld": [f"ld{i}" for i in range(1, 7)],
            "pose": ["x", "y", "z", "qw", "qx", "qy", "qz"],
            "twist": ["vx", "vy", "vz", "wx", "wy", "wz"],
            "acc_home": [f"acc_home{i}" for i in range(1, 7)],
        },
        "signals": rows,
    }
    with open(os.path.join(HERE, "reference.json"), "w") as fh:
        json.dump(out, fh)
    peak = {key: float(np.max(np.abs(np.array(v)))) for key, v in rows.items()}
    print("peaks:", json.dumps(peak))


if __name__ == "__main__":
    main()
