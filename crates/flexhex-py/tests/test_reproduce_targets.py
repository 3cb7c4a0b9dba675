"""flexhex.reproduce(NAME) for every target of `flexhex reproduce list`: the dict equals the
document the CLI prints with --json for the same options (both made by flexhex-io's
serialisers). Only wall-clock entries (yang2016-fig8's wall time and real-time factors, the
keys the golden test skips) differ between two runs and are left out of the comparison."""

import subprocess

import pytest

import flexhex
from test_experiments import cli, run_json

# Small Monte Carlo runs (the whole experiment per run is the same code for any count);
# a non-default seed where the target takes one, so the option is seen to pass through.
OPTIONS = {
    "chen2001-fig3.2": {"experiments": 3, "seed": 2},
    "chen2001-fig3.3": {"experiments": 12, "seed": 3},
    "chen2002-decoupling": {"seed": 2},
    "chen2001-pointing": {"seed": 2},
    "chen2001-ch4": {"seed": 2},
    "isolation": {"seed": 2},
}


def is_timing_key(k):
    k = k.lower()
    return "wall" in k or "elapsed" in k or k.startswith("real_time_factor")


def without_timing(v):
    if isinstance(v, dict):
        return {k: without_timing(x) for k, x in v.items() if not is_timing_key(k)}
    if isinstance(v, list):
        return [without_timing(x) for x in v]
    return v


def cli_targets():
    out = subprocess.run([cli(), "reproduce", "list"], check=True, capture_output=True, text=True).stdout
    return [line.split()[0] for line in out.splitlines() if line.strip()]


def test_python_has_every_cli_target():
    assert sorted(flexhex.TARGETS) == sorted(cli_targets())


@pytest.mark.parametrize("name", flexhex.TARGETS)
def test_reproduce_dict_equals_cli_json(tmp_path, name):
    opts = OPTIONS.get(name, {})
    flags = [x for k, v in opts.items() for x in (f"--{k}", str(v))]
    want = run_json("reproduce", name, *flags, "--out", str(tmp_path), "--json")
    got = flexhex.reproduce(name, **opts)
    # A dict for every target but chen2001-sec5-3, whose document (as the CLI's) is the
    # list of its comparison rows.
    assert isinstance(got, list if name == "chen2001-sec5-3" else dict) and got
    if name == "yang2016-fig8":
        assert got["wall_time_s"] > 0 and got["real_time_factor"] > 0
    assert without_timing(got) == without_timing(want)


def test_reproduce_options_are_checked():
    with pytest.raises(flexhex.ConfigError, match="deterministic"):
        flexhex.reproduce("chen2001-sec5-3", seed=2)
    with pytest.raises(flexhex.ConfigError, match="only seed"):
        flexhex.reproduce("isolation", duration=3)
    with pytest.raises(flexhex.ConfigError, match="not a Monte Carlo target"):
        flexhex.reproduce("yang2016-modes", shard=(1, 2))
