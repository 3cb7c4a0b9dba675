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
