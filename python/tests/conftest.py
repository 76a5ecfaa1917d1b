"""Shared fixtures: the command-line binary the numbers are compared with, and a local Dask
cluster on the loopback interface."""

import os
import pathlib
import shutil

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli() -> str:
    """The `railcurve` binary: $RAILCURVE_CLI, else the workspace's release or debug build."""
    env = os.environ.get("RAILCURVE_CLI")
    if env:
        return env
    for p in (ROOT / "target" / "release" / "railcurve", ROOT / "target" / "debug" / "railcurve"):
        if p.exists():
            return str(p)
    found = shutil.which("railcurve")
    if found:
        return found
    pytest.fail("no railcurve binary: build it (cargo build --release -p railcurve-cli) or set RAILCURVE_CLI")


@pytest.fixture(scope="session")
def dask_client():
    """Two single-threaded worker processes on 127.0.0.1 (nothing listens beyond loopback)."""
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        host="127.0.0.1",
        dashboard_address="127.0.0.1:0",
        processes=True,
    )
    client = distributed.Client(cluster)
    yield client
    client.close()
    cluster.close()
