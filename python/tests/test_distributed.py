"""Dask and Slurm-style sharding give the single-machine tables bit for bit."""

import json
import subprocess

import pytest

import railcurve as rc

rcd = pytest.importorskip("railcurve.dask")


def test_dask_sweep_is_bit_identical(dask_client):
    m = rc.Model("conventional", set={"k_py": "1e5 lbf/ft"})
    kw = dict(vary="k_px=1e4 lbf/ft:1e7 lbf/ft:50", log=True, curve_deg=[2.5, 5, 10, 20])
    local = m.sweep(**kw).to_pandas()
    dist = rcd.sweep(dask_client, m, **kw).to_pandas()
    assert len(dist) == 200
    assert dist.equals(local)
    # One library task per Dask job, or several: still the same.
    assert rcd.sweep(dask_client, m, tasks_per_job=1, **kw).to_pandas().equals(local)
    assert rcd.sweep(dask_client, m, tasks_per_job=5, **kw).to_pandas().equals(local)


def test_dask_roughness_matches_local_and_cli_shards(dask_client, cli, tmp_path):
    m = rc.Model("conventional")
    kw = dict(realisations=4, fra_class=6, mu_range=(0.3, 0.5), seed=3, tangent_m=5, spiral_ft=30, curve_m=5, every_m=1.0)
    local = m.roughness(**kw)
    dist = rcd.roughness(dask_client, m, **kw)
    assert dist.to_dict() == local.to_dict()
    # The command line's shards hold the same realisations at full precision.
    for i in range(2):
        p = subprocess.run(
            [cli, "roughness", "conventional", "--realisations", "4", "--fra-class", "6",
             "--mu-range", "0.3:0.5", "--seed", "3", "--tangent-m", "5", "--spiral-ft", "30",
             "--curve-m", "5", "--every-m", "1", "--shard", f"{i}/2", "--out", str(tmp_path)],
            capture_output=True, text=True,
        )
        assert p.returncode == 0, p.stderr
    shard_rows = []
    for f in sorted(tmp_path.glob("shard-*.json")):
        shard_rows.extend(json.loads(f.read_text())["results"])
    shard_rows.sort(key=lambda r: r["index"])
    assert shard_rows == local.realisations


def test_dask_sweep_on_a_separately_started_scheduler(tmp_path):
    """The route of a real cluster: `dask scheduler` and `dask worker` started as their own
    processes (on 127.0.0.1, dashboards on ephemeral loopback ports), a Client given the
    scheduler's address; the table is the local one."""
    import os
    import shutil
    import sys
    import time

    distributed = pytest.importorskip("distributed")
    dask_cli = shutil.which("dask", path=os.path.dirname(sys.executable)) or shutil.which("dask")
    if dask_cli is None:
        pytest.fail("the `dask` command of dask[distributed] is not installed next to this Python")
    sf = tmp_path / "scheduler.json"
    sched = subprocess.Popen(
        [dask_cli, "scheduler", "--host", "127.0.0.1", "--port", "0", "--dashboard-address", "127.0.0.1:0",
         "--scheduler-file", str(sf)],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    worker = None
    try:
        for _ in range(300):
            if sf.exists() and sf.stat().st_size > 0:
                break
            time.sleep(0.1)
        address = json.loads(sf.read_text())["address"]
        worker = subprocess.Popen(
            [dask_cli, "worker", address, "--nworkers", "2", "--nthreads", "1", "--host", "127.0.0.1",
             "--dashboard-address", "127.0.0.1:0"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )
        with distributed.Client(address, timeout=60) as client:
            client.wait_for_workers(2, timeout=60)
            m = rc.Model("self-steered")
            kw = dict(vary="k_px=1e4 lbf/ft:1e6 lbf/ft:20", log=True, curve_deg=[5, 10])
            assert rcd.sweep(client, m, **kw).to_pandas().equals(m.sweep(**kw).to_pandas())
    finally:
        for p in (worker, sched):
            if p is not None:
                p.terminate()
                try:
                    p.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    p.kill()
