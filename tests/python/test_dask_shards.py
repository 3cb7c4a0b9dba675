"""Four shards of chen2001-fig3.3 run on a Dask LocalCluster (2 worker processes) and merged
with `flexhex merge` equal one run byte for byte."""
import os
import subprocess
from pathlib import Path

BIN = os.environ.get("FLEXHEX_BIN", str(Path(__file__).resolve().parents[2] / "target/release/flexhex"))
ARGS = ["reproduce", "chen2001-fig3.3", "--experiments", "40", "--seed", "7", "--json"]


def run_shard(k, out):
    subprocess.run([BIN, *ARGS, "--shard", f"{k}/4", "--out", out], check=True, capture_output=True)
    return k


def test_dask_four_shards_equal_one_run(tmp_path):
    from dask.distributed import Client, LocalCluster

    shards = tmp_path / "shards"
    with LocalCluster(n_workers=2, processes=True, host="127.0.0.1") as cluster, Client(cluster) as client:
        done = client.gather(client.map(run_shard, [1, 2, 3, 4], out=str(shards)))
    assert sorted(done) == [1, 2, 3, 4]
    subprocess.run([BIN, "merge", str(shards), "--out", str(tmp_path / "merged"), "--json"], check=True, capture_output=True)
    subprocess.run([BIN, *ARGS, "--out", str(tmp_path / "single")], check=True, capture_output=True)
    for name in ["chen2001_fig3_3.json", "chen2001_fig3_3.svg"]:
        assert (tmp_path / "merged" / name).read_bytes() == (tmp_path / "single" / name).read_bytes()


def python_shard(k):
    import flexhex

    return flexhex.reproduce("chen2001-fig3.3", shard=(k, 4), experiments=40, seed=7)


def test_dask_python_shards_merged_equal_one_run_and_the_cli_json(tmp_path):
    """The same study through the Python package: shards mapped on the cluster as Python
    calls (partials travel as dicts), flexhex.merge in the client; equal to the single run and
    to the CLI's chen2001_fig3_3.json."""
    import json

    import flexhex
    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, processes=True, host="127.0.0.1") as cluster, Client(cluster) as client:
        parts = client.gather(client.map(python_shard, [1, 2, 3, 4]))
    assert sorted(p["shard"] for p in parts) == ["1/4", "2/4", "3/4", "4/4"]
    merged = flexhex.merge(parts)
    assert merged == flexhex.reproduce("chen2001-fig3.3", experiments=40, seed=7)
    subprocess.run([BIN, *ARGS, "--out", str(tmp_path / "single")], check=True, capture_output=True)
    assert merged == json.loads((tmp_path / "single" / "chen2001_fig3_3.json").read_text())
