"""Design studies from Python: the same document as ``ridelab study --json``,
the same result on a Dask ``LocalCluster`` of two worker processes as in
this process (bit for bit), a study that survives a killed worker, and the
refusals before any point runs."""

import json
import os
import signal
import threading
import time

import pytest

import ridelab
from conftest import CAB_CHASSIS, ROOT


def sweep(points=6, duration=3.0):
    """A Latin-hypercube sweep on the cab-and-chassis machine (not the preset)."""
    return {
        "study": {"kind": "sweep", "vehicle": str(CAB_CHASSIS), "mount": "soft", "sampling": "lhs",
                  "samples": points, "seed": 5},
        "run": {"duration_s": duration, "settle_s": 1.0, "speed_m_per_s": 3.0},
        "parameter": [
            {"path": "connection.seat_suspension.element.stiffness_n_per_m", "range": [8000.0, 30000.0]},
            {"path": "mounts.variants.soft.elements.*.damping_n_s_per_m", "range": [500.0, 2000.0],
             "scale": "log"},
        ],
        "objective": [{"response": "seat_heave", "metric": "weighted_rms"}],
    }


def test_a_study_file_equals_the_cli(cli_json):
    path = ROOT / "examples" / "studies" / "cab_chassis_sweep.toml"
    py = ridelab.study(path)
    cli = cli_json("study", path)
    assert py == cli
    assert len(py["points"]) == 6 and all(p["status"] == "ok" for p in py["points"])


def test_a_dict_study_runs_and_reads_into_pandas():
    result = ridelab.study(sweep(points=4))
    assert result["kind"] == "sweep" and len(result["points"]) == 4
    pd = pytest.importorskip("pandas")
    df = ridelab.to_dataframe(result)
    assert list(df["index"]) == [0, 1, 2, 3]
    assert (df["seat_heave.weighted_rms"] > 0).all()
    assert len(pd.DataFrame(result["points"])) == 4


def test_dask_gives_the_local_result_bit_for_bit(dask_client):
    study = sweep(points=8)
    local = ridelab.study(study, threads=1)
    for batch in (1, 3, None):
        distributed = ridelab.study(study, client=dask_client, batch_size=batch)
        assert json.dumps(distributed, sort_keys=True) == json.dumps(local, sort_keys=True), batch


def test_an_optimisation_runs_as_one_task(dask_client):
    study = sweep()
    study["study"] = {"kind": "optimise", "vehicle": str(CAB_CHASSIS), "mount": "soft", "max_runs": 6}
    local = ridelab.study(study)
    assert ridelab.study(study, client=dask_client) == local


def test_a_killed_worker_costs_only_its_points(dask_client):
    study = sweep(points=24, duration=20.0)
    local = ridelab.study(study, threads=1)
    pids = dask_client.run(os.getpid)
    assert len(pids) == 2
    result = {}

    def run():
        result["study"] = ridelab.study(study, client=dask_client, batch_size=1)

    t = threading.Thread(target=run)
    t.start()
    # Kill a worker process while it holds points of the study.
    victim = None
    deadline = time.time() + 60
    while victim is None and time.time() < deadline:
        busy = [addr for addr, tasks in dask_client.processing().items() if tasks and addr in pids]
        if busy:
            victim = busy[0]
        else:
            time.sleep(0.005)
    assert victim is not None, "no worker took a point"
    assert t.is_alive(), "the study finished before the worker could be killed"
    os.kill(pids[victim], signal.SIGKILL)
    t.join(timeout=300)
    assert not t.is_alive(), "the study did not finish after a worker was killed"
    assert json.dumps(result["study"], sort_keys=True) == json.dumps(local, sort_keys=True)
    # The nanny starts a new worker process in its place.
    deadline = time.time() + 60
    while time.time() < deadline:
        try:
            after = dask_client.run(os.getpid)
            if len(after) == 2 and pids[victim] not in after.values():
                break
        except OSError:
            pass
        time.sleep(0.2)
    assert len(after) == 2 and pids[victim] not in after.values()


def test_refusals_before_any_point_runs(tmp_path):
    with pytest.raises(TypeError, match="client must be a dask.distributed.Client"):
        ridelab.study(sweep(), client="localhost:8786")
    bad = sweep()
    bad["study"]["kind"] = "sweeep"
    with pytest.raises(ValueError, match="study.kind"):
        ridelab.study(bad)
    bad = sweep()
    bad["parameter"][0]["path"] = "connection.nope.element.stiffness_n_per_m"
    with pytest.raises(ValueError, match=r"parameter\[0\]\.path.*nearest"):
        ridelab.study(bad)
    with pytest.raises(ValueError, match="cannot read"):
        ridelab.study(tmp_path / "missing.toml")
    with pytest.raises(TypeError, match="file path or a dict"):
        ridelab.study(42)


def test_a_drum_sweep_reads_its_modes_into_pandas():
    # Two points of the drum-and-frame reference problem: contact, double jump.
    pytest.importorskip("pandas")
    result = ridelab.study({
        "study": {"kind": "sweep", "vehicle": str(ROOT / "examples" / "vehicles" / "drum_frame.toml")},
        "run": {"duration_s": 10.0, "settle_s": 5.0},
        "parameter": [
            {"path": "connection.soil.element.*_stiffness_n_per_m", "values": [50e6, 100e6]},
            {"path": "run.excitation.eccentric_moment_kg_m", "values": [3.0, 5.0]},
        ],
        "objective": [{"response": "compaction", "metric": "rmv", "goal": "maximise"}],
    })
    df = ridelab.to_dataframe(result).set_index("index")
    modes = dict(zip(zip(df["connection.soil.element.*_stiffness_n_per_m"],
                         df["run.excitation.eccentric_moment_kg_m"]), df["drum_mode"]))
    assert modes[(50e6, 3.0)] == "contact"
    assert modes[(100e6, 5.0)] == "double_jump"
    assert (df["compaction.mode_index"] == df["drum_mode"].map(
        {"contact": 0, "partial_uplift": 1, "double_jump": 2, "rocking": 3, "chaotic": 4,
         "periodic": 5})).all()
