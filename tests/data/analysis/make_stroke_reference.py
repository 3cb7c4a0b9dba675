"""Independent reference for `flexhex stroke` (numpy only, no flexhex code).

Reads `examples/dehaeze_general.toml` (Dehaeze's general platform; {P} at the centre of mass of
his top plate, z = 90 mm) and, about his kinematic frame {B} 45 mm above it (`ABOUT_P`, the
test's `--about 0,0,0.045`; "the centre of mass" below means that point), for the mobility +-50 um in x, y, z and +-30 urad about x, y
(rotation vector in {B} axes about the centre of mass, then translation), computes the strut
Jacobian about the centre of mass (rows [r_i x u_i, u_i], chi = [theta; t]), the per-axis
first-order ranges |J_ik| m_k, the first-order box sum_k |J_ik| m_k, and the exact inverse
kinematics (Rodrigues' formula) over the 32 corners of the box. Writes
`stroke_reference.json`. Run: `PYTHONPATH=<numpy> python3 make_stroke_reference.py` (numpy 2.4,
Python 3.11 for tomllib).
"""
import json
import os
import tomllib
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
CONFIG = os.path.join(HERE, "..", "..", "..", "examples", "dehaeze_general.toml")
# chi order [rx, ry, rz, x, y, z]
MOBILITY = np.array([30e-6, 30e-6, 0.0, 50e-6, 50e-6, 50e-6])
# Reference point of the motion and the Jacobian in {P} (Dehaeze's {B}: MO_B = 45 mm above {M}).
ABOUT_P = np.array([0.0, 0.0, 0.045])


def rodrigues(theta, v):
    t = np.linalg.norm(theta)
    if t == 0.0:
        return v
    k = theta / t
    return v * np.cos(t) + np.cross(k, v) * np.sin(t) + k * np.dot(k, v) * (1 - np.cos(t))


def main():
    cfg = tomllib.load(open(CONFIG, "rb"))
    q = np.array(cfg["base"]["joints"])
    p = np.array(cfg["payload"]["joints"])
    c = np.array(cfg["payload"]["com"]) + ABOUT_P
    u = (p - q) / np.linalg.norm(p - q, axis=1)[:, None]
    j = np.hstack([np.cross(p - c, u), u])
    per_axis = np.abs(j) * MOBILITY[None, :]
    box = per_axis.sum(axis=1)
    home = np.linalg.norm(p - q, axis=1)
    axes = [k for k in range(6) if MOBILITY[k] > 0]
    lo, hi = np.full(6, np.inf), np.full(6, -np.inf)
    for corner in range(2 ** len(axes)):
        chi = np.zeros(6)
        for b, k in enumerate(axes):
            chi[k] = MOBILITY[k] if corner >> b & 1 else -MOBILITY[k]
        for i in range(6):
            pi = c + chi[3:] + rodrigues(chi[:3], p[i] - c)
            dl = np.linalg.norm(pi - q[i]) - home[i]
            lo[i], hi[i] = min(lo[i], dl), max(hi[i], dl)
    names = ["rx", "ry", "rz", "x", "y", "z"]
    json.dump(dict(
        made_by="make_stroke_reference.py (numpy %s)" % np.__version__,
        jacobian=j.tolist(),
        per_axis_jacobian={names[k]: per_axis[:, k].tolist() for k in range(6)},
        jacobian_box_max=box.tolist(),
        ik_corners_min=lo.tolist(),
        ik_corners_max=hi.tolist(),
        corners=2 ** len(axes),
    ), open(os.path.join(HERE, "stroke_reference.json"), "w"), indent=1)


if __name__ == "__main__":
    main()
