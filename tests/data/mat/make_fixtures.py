"""Make the MAT-file fixtures of tests/data/mat (see README.md).

Run from the repository root with a Python that has numpy and scipy:
    python3 -m venv /tmp/matvenv && /tmp/matvenv/bin/pip install numpy scipy
    /tmp/matvenv/bin/python tests/data/mat/make_fixtures.py
then the Octave half:
    octave --no-gui --quiet tests/data/mat/make_octave.m
"""
import os
import numpy as np
import scipy
import scipy.io as sio

HERE = os.path.dirname(os.path.abspath(__file__))
RATE = 5000.0
N = 256

# The UW Mp of Chen 2001 Sec. 3.4 (kg); fb = Mp acc exactly (up to rounding), plus fm.
MP = np.array([
    [4.688, 0.198, -0.404, 1.798, -0.405, 0.611],
    [0.198, 4.688, 0.611, -0.405, 1.798, -0.404],
    [-0.404, 0.611, 4.688, 0.198, -0.404, 1.798],
    [1.798, -0.405, 0.198, 4.688, 0.611, -0.404],
    [-0.405, 1.798, -0.404, 0.611, 4.688, 0.198],
    [0.611, -0.404, 1.798, -0.404, 0.198, 4.688],
])
rng = np.random.default_rng(20261218)
acc = rng.standard_normal((N, 6))
fb = acc @ MP.T + 0.01 * rng.standard_normal((N, 6))
fm = rng.standard_normal((N, 6))
t = np.arange(N) / RATE

names = ["time"] + [f"fb{i}" for i in range(1, 7)] + [f"acc{i}" for i in range(1, 7)] + [
    f"fm{i}" for i in range(1, 7)]
data = np.column_stack([t, fb, acc, fm])

# The CSV twin: shortest round-trip decimal (repr), so both parse to the same doubles.
with open(os.path.join(HERE, "dataset.csv"), "w") as f:
    f.write(f"# rate_hz={RATE:g}\n")
    f.write(",".join(names) + "\n")
    for row in data:
        f.write(",".join(repr(float(x)) for x in row) + "\n")

cols = {n: data[:, k] for k, n in enumerate(names)}
# 1. named variables, column vectors, uncompressed (v5/v6)
sio.savemat(os.path.join(HERE, "scipy_vars_v6.mat"), dict(cols, rate_hz=RATE),
            do_compression=False, oned_as="column")
# 2. named variables, row vectors, compressed (v7)
sio.savemat(os.path.join(HERE, "scipy_vars_v7.mat"), cols, do_compression=True, oned_as="row")
# 3. one N x k matrix with a `columns` cell array of names
sio.savemat(os.path.join(HERE, "scipy_matrix_columns.mat"),
            {"data": data, "columns": np.array(names, dtype=object).reshape(1, -1),
             "rate_hz": RATE},
            do_compression=True)
# 4. the dSPACE ControlDesk shape: exp.X.Data (time), exp.Y(k).Name / .Data, shuffled
order = [13, 7, 1, 14, 8, 2, 15, 9, 3, 16, 10, 4, 17, 11, 5, 18, 12, 6]
y = np.empty((1, len(order)), dtype=[("Name", "O"), ("Data", "O"), ("Unit", "O")])
for k, c in enumerate(order):
    y[0, k] = (f"Model Root/sensors/{names[c]}", data[:, c].reshape(1, -1), "N")
exp = {"X": {"Name": "Time", "Data": t.reshape(1, -1)}, "Y": y,
       "Description": "flexhex fixture in the dSPACE layout"}
sio.savemat(os.path.join(HERE, "scipy_dspace.mat"), {"exp": exp}, do_compression=True)
with open(os.path.join(HERE, "dspace_map.toml"), "w") as f:
    f.write("# channel map of scipy_dspace.mat / octave_dspace.mat: column = path in the file\n")
    f.write('time = "exp.X.Data"\n')
    for k, c in enumerate(order):
        if k == 0:
            # one channel selected by name instead of index
            f.write(f'{names[c]} = "exp.Y(Name=\\"Model Root/sensors/{names[c]}\\").Data"\n')
        else:
            f.write(f'{names[c]} = "exp.Y({k + 1}).Data"\n')
print("numpy", np.__version__, "scipy", scipy.__version__)

# make_octave.m writes exp.Y in file order (fb1..fb6, acc1..acc6, fm1..fm6)
with open(os.path.join(HERE, "octave_dspace_map.toml"), "w") as f:
    f.write("# channel map of octave_dspace.mat (written by make_fixtures.py)\n")
    f.write('time = "exp.X.Data"\n')
    for k, n in enumerate(names[1:]):
        f.write(f'{n} = "exp.Y({k + 1}).Data"\n')
