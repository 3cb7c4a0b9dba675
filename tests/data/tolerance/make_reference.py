"""Independent reference for `flexhex::scenario::tolerance` (numpy only, no flexhex code).

Input: `uw_hexapod.json`, the nominal UW hexapod exactly as the study stores it (the
`options.hexapod` of `flexhex tolerance --preset uw --spread typical --experiments 2
--shard 1/1`'s partial file). For three deviation vectors d (61 parameters, the order of the
module doc: base joints xyz, payload joints xyz, log strut stiffness, log damping, log
moving mass, log payload mass, CoM shift xyz in {P}, log I_xx, I_yy, I_zz) it applies the
perturbation as documented, builds the strut Jacobian from the joint points, the joint-space
mass matrix Mp = J^-T Mx J^-1 + Ms (Chen 2001 eq. 1.10), the natural frequencies from
K v = w^2 Mp v, and the Cartesian stiffness J_o^T K J_o about the nominal centre of mass.
Writes `reference.json`. Run: `PYTHONPATH=<numpy> python3 make_reference.py` (numpy 2.4).
"""
import json
import numpy as np

TYPICAL = dict(joint_position_m=10e-6, strut_stiffness_rel=0.05, strut_damping_rel=0.10,
               strut_moving_mass_rel=0.02, payload_mass_rel=0.01, payload_com_m=0.5e-3,
               payload_inertia_rel=0.05)


def stds():
    s = TYPICAL
    return np.array([s["joint_position_m"]] * 36 + [s["strut_stiffness_rel"]] * 6
                    + [s["strut_damping_rel"]] * 6 + [s["strut_moving_mass_rel"]] * 6
                    + [s["payload_mass_rel"]] + [s["payload_com_m"]] * 3
                    + [s["payload_inertia_rel"]] * 3)


def quat_to_matrix(i, j, k, w):
    return np.array([
        [1 - 2 * (j * j + k * k), 2 * (i * j - k * w), 2 * (i * k + j * w)],
        [2 * (i * j + k * w), 1 - 2 * (i * i + k * k), 2 * (j * k - i * w)],
        [2 * (i * k - j * w), 2 * (j * k + i * w), 1 - 2 * (i * i + j * j)],
    ])


def outputs(h, d):
    q = np.array(h["base_b"]) + d[0:18].reshape(6, 3)
    com = d[55:58]
    p_p = np.array(h["payload_p"]) + d[18:36].reshape(6, 3) - com
    r = quat_to_matrix(*h["home_rotation_ijkw"])
    t0 = np.array(h["home_translation_b"])
    t = t0 + r @ com
    k = np.array([s["stiffness"] for s in h["struts"]]) * np.exp(d[36:42])
    ms = np.array([s["moving_mass"] for s in h["struts"]]) * np.exp(d[48:54])
    m = h["payload_mass"] * np.exp(d[54])
    dm = np.diag(np.exp(0.5 * d[58:61]))
    inertia = dm @ np.array(h["payload_inertia_c"]) @ dm
    p_b = (r @ p_p.T).T + t

    def jac(o):
        rows = []
        for i in range(6):
            u = p_b[i] - q[i]
            u = u / np.linalg.norm(u)
            rows.append(np.concatenate([np.cross(p_b[i] - o, u), u]))
        return np.array(rows)

    j = jac(t)
    mx = np.zeros((6, 6))
    mx[:3, :3] = r @ inertia @ r.T
    mx[3:, 3:] = m * np.eye(3)
    jinv = np.linalg.inv(j)
    mp = jinv.T @ mx @ jinv + np.diag(ms)
    lam = np.linalg.eigvals(np.linalg.solve(mp, np.diag(k)))
    modes = np.sort(np.sqrt(np.real(lam))) / (2 * np.pi)
    jo = jac(t0)  # about the nominal centre of mass (it stays at t0 in {B})
    kc = jo.T @ np.diag(k) @ jo
    return modes, np.diag(kc)


def main():
    h = json.load(open("uw_hexapod.json"))
    sd = stds()
    cases = []
    for scale, shift in [(3.0, 0), (1.0, 5), (0.0, 0)]:
        idx = np.arange(61)
        d = scale * sd * (((idx * 37 + 11 + shift) % 17) / 8.0 - 1.0)
        modes, kd = outputs(h, d)
        cases.append(dict(scale=scale, shift=shift, deviation=d.tolist(),
                          modes_hz=modes.tolist(), stiffness_diag=kd.tolist()))
    json.dump(dict(made_by="make_reference.py (numpy %s)" % np.__version__, cases=cases),
              open("reference.json", "w"), indent=1)


if __name__ == "__main__":
    main()
