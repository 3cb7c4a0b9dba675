"""Load flexhex's MAT outputs with scipy and check them against the JSON twins.

    python3 check_outputs.py DIR            # check DIR/{dec,m}.mat against DIR/{dec,m}.json
    python3 check_outputs.py DIR --store F  # also write what scipy read to F (JSON)

DIR/dec.* come from `flexhex decouple --preset uw --method similarity --json --out dec.mat`
and DIR/m.* from `flexhex model --preset uw --json` / `--out m.mat`. Every numeric key of
the JSON must be a variable of the same name in the MAT-file holding exactly the same
doubles (a JSON array of rows is the matrix; a flat list is a 1 x n row); strings must be
char arrays with the same text. Exits 1 with a message on the first mismatch.
"""
import json
import sys
import numpy as np
import scipy.io as sio


def check(mat_path, json_path):
    doc = json.load(open(json_path))
    mat = sio.loadmat(mat_path)
    seen = {}
    for key, val in doc.items():
        if key not in mat:
            sys.exit(f"{mat_path}: variable {key!r} missing (has {sorted(k for k in mat if not k.startswith('__'))})")
        got = mat[key]
        if isinstance(val, str):
            if got.size != 1 or str(got[0]) != val:
                sys.exit(f"{mat_path}: {key} = {got!r}, JSON has {val!r}")
            seen[key] = val
            continue
        if isinstance(val, (int, float)) or (isinstance(val, list) and val and all(
                isinstance(r, (int, float)) or (isinstance(r, list) and all(isinstance(x, (int, float)) for x in r))
                for r in val)):
            want = np.array(val, dtype=float)
            want = want.reshape(1, -1) if want.ndim <= 1 else want
            if got.dtype != np.float64 or got.shape != want.shape or not np.array_equal(got, want):
                sys.exit(f"{mat_path}: {key} is {got.dtype} {got.shape}, JSON {want.shape}: values differ")
            seen[key] = got.tolist()
    return seen


def main():
    d = sys.argv[1]
    out = {"decouple": check(f"{d}/dec.mat", f"{d}/dec.json"),
           "model": check(f"{d}/m.mat", f"{d}/m.json")}
    if "--store" in sys.argv:
        out["scipy"] = sio.__name__ + " " + __import__("scipy").__version__
        json.dump(out, open(sys.argv[sys.argv.index("--store") + 1], "w"), indent=1)
    print("ok", len(out["decouple"]), "decouple and", len(out["model"]), "model variables")


main()
