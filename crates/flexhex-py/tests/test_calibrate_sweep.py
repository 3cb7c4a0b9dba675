"""flexhex.calibrate(..., experiments=N): the Monte Carlo of the calibration over seeds,
equal to `flexhex calibrate --experiments N --json`; four shards merged (flexhex.merge, any
order) equal one run exactly, and so does the CLI's merge of the Python partials. The
statistics are checked against numpy (mean, ddof=1 std, linear percentiles). A short record
on the linear plant keeps each calibration fast."""

import json

import numpy as np
import pytest

import flexhex
from test_experiments import run_json

SHORT = dict(plant="linear", samples=8192, nperseg=512, validation_samples=4096)
FLAGS = ["--plant", "linear", "--samples", "8192", "--nperseg", "512", "--validation-samples", "4096"]


@pytest.fixture(scope="module")
def sweep():
    return flexhex.calibrate(seed=3, experiments=4, **SHORT)


def test_sweep_equals_cli_json(tmp_path, sweep):
    cli = run_json("calibrate", *FLAGS, "--experiments", "4", "--seed", "3", "--out", str(tmp_path), "--json")
    assert sweep == cli


def test_four_shards_merged_equal_one_run_and_the_cli_merge(tmp_path, sweep):
    parts = [flexhex.calibrate(seed=3, experiments=4, shard=(k, 4), **SHORT) for k in [2, 4, 1, 3]]
    assert [p["shard"] for p in parts] == ["2/4", "4/4", "1/4", "3/4"]
    assert flexhex.merge(parts) == sweep
    for p in parts:
        (tmp_path / f"partial-{p['shard'].replace('/', '-of-')}.json").write_text(json.dumps(p))
    assert run_json("merge", str(tmp_path), "--out", str(tmp_path / "m"), "--json") == sweep


def test_sweep_statistics_equal_numpy(sweep):
    per = sweep["per_experiment"]
    for j, d in enumerate(sweep["separation_db"]):
        v = np.array([e["separation_db"][j] for e in per])
        s = d["separation_db"]
        np.testing.assert_allclose(s["mean"], v.mean(), rtol=1e-12)
        np.testing.assert_allclose(s["std"], v.std(ddof=1), rtol=1e-9)
        for q in [5, 25, 50, 75, 95]:
            np.testing.assert_allclose(s[f"p{q}"], np.percentile(v, q), rtol=1e-12)
        assert s["min"] == v.min() and s["max"] == v.max()
    e = np.array([x["mp_relative_error"] for x in per])
    np.testing.assert_allclose(sweep["mp_relative_error"]["p50"], np.median(e), rtol=1e-12)


def test_sweep_errors_are_typed():
    with pytest.raises(flexhex.ConfigError, match="at least 2"):
        flexhex.calibrate(experiments=1, **SHORT)
    with pytest.raises(flexhex.ConfigError, match="unknown sweep option"):
        flexhex.calibrate(experiments=2, data="x.csv")
    with pytest.raises(flexhex.ConfigError, match="K/N"):
        flexhex.calibrate(experiments=2, shard=(3, 2), **SHORT)
