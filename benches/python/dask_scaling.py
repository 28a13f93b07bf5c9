"""A 200-point study on a Dask LocalCluster of one worker process against
two (one thread each), in alternated rounds, and the local run; checks that
every result is the same.

The study: a Latin-hypercube sweep of six HPI mount parameters of the
preset (the sweep of `crates/ridelab-study/benches/study.rs`) with 60 s
runs by default, the roller's usual run; with 5 s runs the whole study is
about 2 s of work and Dask's fixed cost per study (about 0.3 s here) is a
visible part of it.

    python benches/python/dask_scaling.py [ROUNDS] [DURATION_S] [BATCH_SIZE]
"""

import json
import statistics
import sys
import time

from distributed import Client, LocalCluster

import ridelab

PARAMS = [
    ("(front *)\".orifice_damping_n_s2_per_m2", 10000.0, 40000.0),
    ("(rear *)\".orifice_damping_n_s2_per_m2", 2250.0, 9000.0),
    ("(front *)\".static_stiffness_n_per_m", 455000.0, 1820000.0),
    ("(rear *)\".static_stiffness_n_per_m", 60000.0, 240000.0),
    ("(front *)\".surge_damping", 6200.0, 24800.0),
    ("(rear *)\".surge_damping", 5350.0, 21400.0),
]

STUDY = {
    "study": {"kind": "sweep", "preset": "jiao2020", "mount": "hpi", "sampling": "lhs", "samples": 200, "seed": 17},
    "run": {"duration_s": 60.0, "settle_s": 1.0, "terrain": {"scale": 0.14266}},
    "parameter": [
        {"path": f'mounts.variants.hpi.elements."cab mount * {p}', "range": [lo, hi], "scale": "log"}
        for p, lo, hi in PARAMS
    ],
    "objective": [{"response": "seat_heave", "metric": "weighted_rms"}],
}


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    if len(sys.argv) > 2:
        STUDY["run"]["duration_s"] = float(sys.argv[2])
    batch = int(sys.argv[3]) if len(sys.argv) > 3 else None
    local = json.dumps(ridelab.study(STUDY, threads=1), sort_keys=True)
    clients = {}
    for n in (1, 2):
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                               silence_logs=40)
        clients[n] = (cluster, Client(cluster))
        ridelab.study(STUDY, client=clients[n][1])  # warm-up: imports, each worker's terrain
    times = {1: [], 2: []}
    # The same study in this process on rayon threads, in the same rounds: the
    # host's own two-core speed-up, the baseline for Dask's.
    threads = {1: [], 2: []}
    for r in range(rounds):
        for n in (1, 2) if r % 2 == 0 else (2, 1):
            t = time.perf_counter()
            result = ridelab.study(STUDY, client=clients[n][1], batch_size=batch)
            times[n].append(time.perf_counter() - t)
            assert json.dumps(result, sort_keys=True) == local, "a distributed result differs from the local one"
            t = time.perf_counter()
            result = ridelab.study(STUDY, threads=n)
            threads[n].append(time.perf_counter() - t)
            assert json.dumps(result, sort_keys=True) == local
    med = statistics.median
    print(f"200 points of {STUDY['run']['duration_s']:g} s, batch size {batch or 'default'}, {rounds} alternated rounds; every result equal to the local run")
    print(f"1 worker : {', '.join(f'{x:.2f}' for x in times[1])} s (median {med(times[1]):.2f})")
    print(f"2 workers: {', '.join(f'{x:.2f}' for x in times[2])} s (median {med(times[2]):.2f})")
    print(f"speed-up (median 1 / median 2): {med(times[1]) / med(times[2]):.2f}x")
    print(f"in-process rayon, same rounds: 1 thread {med(threads[1]):.2f} s, 2 threads {med(threads[2]):.2f} s, "
          f"{med(threads[1]) / med(threads[2]):.2f}x")
    for cluster, client in clients.values():
        client.close()
        cluster.close()


if __name__ == "__main__":
    main()
