"""simulate, decouple, calibrate, reproduce and merge: equal to the CLI's outputs, shards merged
equal one run, pickling, errors."""

import json
import os
import pathlib
import pickle
import subprocess

import numpy as np
import pytest

import flexhex

ROOT = pathlib.Path(__file__).resolve().parents[3]


def cli():
    exe = os.environ.get("FLEXHEX_CLI", str(ROOT / "target" / "release" / "flexhex"))
    if not pathlib.Path(exe).exists():
        pytest.skip(f"no release CLI at {exe} (cargo build --release -p flexhex-cli)")
    return exe


def run_json(*args):
    return json.loads(subprocess.run([cli(), *args], check=True, capture_output=True, text=True).stdout)


def read_csv(path):
    """A flexhex CSV (``#`` comments, a header line) as {column: array}."""
    lines = [l for l in pathlib.Path(path).read_text().splitlines() if l and not l.startswith("#")]
    names = lines[0].split(",")
    data = np.array([[float(x) for x in l.split(",")] for l in lines[1:]])
    return {n: data[:, i] for i, n in enumerate(names)}


@pytest.mark.parametrize("plant", ["nonlinear", "linear"])
def test_simulate_equals_cli_dataset(tmp_path, plant):
    exc, out = tmp_path / "exc.csv", tmp_path / "data.csv"
    subprocess.run([cli(), "excite", "--samples", "3000", "--seed", "5", "--out", str(exc)], check=True, capture_output=True)
    subprocess.run([cli(), "simulate", "--excitation", str(exc), "--plant", plant, "--seed", "3", "--out", str(out)],
                   check=True, capture_output=True)
    e = read_csv(exc)
    t = e["time"]
    rate = (len(t) - 1) / (t[-1] - t[0])  # as `flexhex simulate` derives it
    fm = np.column_stack([e[f"fm{i}"] for i in range(1, 7)])
    got = flexhex.simulate(flexhex.Hexapod.preset("uw"), fm, rate, plant=plant, seed=3)
    d = read_csv(out)
    for key in ["fm", "fb", "acc"]:
        want = np.column_stack([d[f"{key}{i}"] for i in range(1, 7)])
        np.testing.assert_array_equal(got[key], want, err_msg=key)
    assert got["fm"].shape == (3000, 6) and got["t"].shape == (3000,)
    assert set(got["saturation"]) >= {"dac", "force_adc", "acc_adc", "stroke"}


def test_simulate_identify_recovers_the_plant_mp():
    """Noise excitation through the linear plant, then SPDE: Mp within 2 % (Chen 2001 eq. 3.11)."""
    h = flexhex.Hexapod.preset("uw")
    rng = np.random.default_rng(2)
    fm = 4.0 * rng.normal(size=(40000, 6))
    d = flexhex.simulate(h, fm, 5000.0, plant="linear", seed=1)
    mp = h.model().mass_matrix
    est = flexhex.identify(d["acc"], d["fb"]).estimate
    assert np.linalg.norm(est - mp) / np.linalg.norm(mp) < 0.02


def test_simulate_errors_are_typed():
    h = flexhex.Hexapod.preset("uw")
    with pytest.raises(flexhex.DataError, match="fm"):
        flexhex.simulate(h, np.zeros((100, 5)), 5000.0)
    with pytest.raises(flexhex.DataError, match=r"fm\[3, 2\]"):
        fm = np.zeros((100, 6))
        fm[3, 2] = np.nan
        flexhex.simulate(h, fm, 5000.0)
    with pytest.raises(flexhex.ConfigError, match="plant"):
        flexhex.simulate(h, np.zeros((100, 6)), 5000.0, plant="quantum")


@pytest.mark.parametrize("method,problem", [("jacobian-transpose", "dirty"), ("similarity", "dirty"),
                                            ("congruence", "quiet"), ("pointing", "pointing")])
def test_decouple_equals_cli_json(method, problem):
    doc = run_json("decouple", "--preset", "uw", "--method", method, "--problem", problem, "--json")
    d = flexhex.decouple(flexhex.Hexapod.preset("uw"), method, problem)
    assert d.doc == doc
    np.testing.assert_array_equal(d.input_transform, np.array(doc["input_transform"]))
    np.testing.assert_array_equal(d.separation_db, np.array(doc["separation_db"]))
    assert pickle.loads(pickle.dumps(d)) == d


def test_decouple_congruence_diagonalizes_mp_and_k_chen2001_eq2_15(uw):
    """T_u = C^-T with C^T Mp C = I and C^T K C diagonal (Chen 2001 eqs. 2.15-2.23)."""
    d = flexhex.decouple(uw, "congruence", "quiet")
    c = np.linalg.inv(d.input_transform).T
    m = uw.model()
    np.testing.assert_allclose(c.T @ m.mass_matrix @ c, np.eye(6), atol=1e-9)
    ck = c.T @ m.stiffness @ c
    np.testing.assert_allclose(ck - np.diag(np.diag(ck)), 0.0, atol=1e-9 * np.abs(ck).max())
    np.testing.assert_allclose(d.output_transform, np.linalg.inv(c), rtol=1e-12)


def test_decouple_about_moves_only_the_jacobian_methods(uw):
    com = flexhex.decouple(uw, "jacobian-transpose")
    off = flexhex.decouple(uw, "jacobian-transpose", about=[0.0, 0.0, 0.05])
    assert not np.allclose(com.input_transform, off.input_transform)
    v0 = flexhex.decouple(uw, "similarity")
    v1 = flexhex.decouple(uw, "similarity", about=[0.0, 0.0, 0.05])
    np.testing.assert_array_equal(v0.input_transform, v1.input_transform)


def test_decouple_errors_are_typed(uw):
    with pytest.raises(flexhex.ConfigError, match="method"):
        flexhex.decouple(uw, "magic")
    with pytest.raises(flexhex.ConfigError, match="problem"):
        flexhex.decouple(uw, "similarity", problem="noisy")
    with pytest.raises(flexhex.DataError, match="band_hz"):
        flexhex.decouple(uw, "similarity", band_hz=(100.0, 30.0))


def test_calibrate_summary_and_report_equal_cli(tmp_path):
    """A short linear-plant calibration: summary = summary.json, _repr_html_ = report.html."""
    out = tmp_path / "rep"
    args = ["calibrate", "--plant", "linear", "--samples", "16384", "--nperseg", "1024", "--seed", "3", "--out", str(out), "--json"]
    doc = run_json(*args)
    c = flexhex.calibrate(seed=3, plant="linear", samples=16384, nperseg=1024)
    assert c.summary == doc == json.loads((out / "summary.json").read_text())
    assert c._repr_html_() == (out / "report.html").read_text()
    assert "<svg" in c._repr_html_()
    assert set(c.separation_db) == {"jacobian_transpose", "design_similarity", "identified_similarity"}
    assert pickle.loads(pickle.dumps(c)) == c


def test_calibrate_errors_are_typed():
    with pytest.raises(flexhex.ConfigError, match="samples"):
        flexhex.calibrate(samples=100, nperseg=1024)
    with pytest.raises(flexhex.ConfigError, match="unknown option"):
        flexhex.calibrate(colour="red")
    with pytest.raises(flexhex.DataError):
        flexhex.calibrate(data="/nonexistent/file.csv")


def test_reproduce_fig3_3_equals_cli_json(tmp_path):
    doc = run_json("reproduce", "chen2001-fig3.3", "--experiments", "20", "--seed", "4", "--out", str(tmp_path), "--json")
    assert flexhex.reproduce("chen2001-fig3.3", experiments=20, seed=4) == doc


def test_reproduce_fig3_2_shard_equals_cli_partial(tmp_path):
    args = ["reproduce", "chen2001-fig3.2", "--experiments", "4", "--seed", "2", "--out", str(tmp_path)]
    subprocess.run([cli(), *args, "--shard", "2/2"], check=True, capture_output=True)
    cli_partial = json.loads((tmp_path / "partial-2-of-2.json").read_text())
    opts = dict(experiments=4, seed=2, samples=cli_partial["options"]["samples"])
    assert flexhex.reproduce("chen2001-fig3.2", shard=(2, 2), **opts) == cli_partial


def test_four_shards_merged_equal_one_run_and_the_cli_merge(tmp_path):
    parts = [flexhex.reproduce("chen2001-fig3.3", shard=(k, 4), experiments=30, seed=9) for k in [3, 1, 4, 2]]
    merged = flexhex.merge(parts)
    assert merged == flexhex.reproduce("chen2001-fig3.3", experiments=30, seed=9)
    for p in parts:
        (tmp_path / f"partial-{p['shard'].replace('/', '-of-')}.json").write_text(json.dumps(p))
    doc = run_json("merge", str(tmp_path), "--out", str(tmp_path / "m"), "--json")
    assert merged == doc


def test_merge_and_reproduce_errors_are_typed():
    parts = [flexhex.reproduce("chen2001-fig3.3", shard=(k, 3), experiments=6, levels=2) for k in [1, 2]]
    with pytest.raises(flexhex.DataError, match="missing shard"):
        flexhex.merge(parts)
    with pytest.raises(flexhex.DataError, match="duplicate"):
        flexhex.merge([parts[0], parts[0], parts[1]])
    with pytest.raises(flexhex.DataError, match="no shards"):
        flexhex.merge([])
    with pytest.raises(flexhex.ConfigError, match="unknown option"):
        flexhex.reproduce("chen2001-fig3.3", colour=1)
    with pytest.raises(flexhex.ConfigError, match="K/N"):
        flexhex.reproduce("chen2001-fig3.3", shard=(5, 4))
    with pytest.raises(flexhex.ConfigError, match="unknown target"):
        flexhex.reproduce("no-such-target")
    with pytest.raises(flexhex.ConfigError, match="experiments"):
        flexhex.reproduce("chen2001-fig3.3", experiments=1)
