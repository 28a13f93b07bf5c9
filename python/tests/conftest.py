"""Shared fixtures: the repository root, the command line binary (the
oracle the package's documents are checked against) and a Dask cluster.

The binary is ``target/release/ridelab`` unless ``RIDELAB_BIN`` names
another; ``.ci/run`` builds it before running pytest.
"""

import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CAB_CHASSIS = ROOT / "examples" / "vehicles" / "cab_chassis.toml"


def cli_binary() -> Path:
    return Path(os.environ.get("RIDELAB_BIN", ROOT / "target" / "release" / "ridelab"))


@pytest.fixture(scope="session")
def cli():
    """Runs ``ridelab ARGS`` and returns (exit code, stdout, stderr)."""
    binary = cli_binary()
    if not binary.exists():
        pytest.fail(f"the ridelab binary is not built at {binary} (cargo build --release -p ridelab-cli)")

    def run(*args):
        p = subprocess.run([str(binary), *map(str, args)], capture_output=True, text=True, cwd=ROOT)
        return p.returncode, p.stdout, p.stderr

    return run


@pytest.fixture(scope="session")
def cli_json(cli):
    def run(*args):
        code, out, err = cli(*args, "--json")
        assert code == 0, err
        return json.loads(out)

    return run


def without_timing(doc):
    """A run summary without its wall-clock times (the only values that
    differ between two runs of the same request)."""
    doc = json.loads(json.dumps(doc))
    solver = doc.get("solver", {})
    for key in ("wall_time_s", "timing"):
        solver.pop(key, None)
    doc.pop("wall_time_s", None)
    return doc


@pytest.fixture(scope="module")
def dask_client():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=40
    )
    client = distributed.Client(cluster)
    yield client
    client.close()
    cluster.close()
