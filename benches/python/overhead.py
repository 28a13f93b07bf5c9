"""ridelab.simulate from Python against the command line, 60 s runs of the
preset with hpi mounts, in interleaved rounds (this host is noisy: each
round times both, alternating which goes first).

Measured per round: (a) the CLI's wall time, `ridelab simulate --mount hpi
--json` as a subprocess (process start, the run, printing the JSON); (b)
`ridelab.simulate(mount="hpi")` in this process (the request, the run, the
JSON parsed into a dict); and each run's own `solver.wall_time_s`.

    python benches/python/overhead.py [ROUNDS] [BINARY]
"""

import statistics
import subprocess
import sys
import time
from pathlib import Path

import ridelab

ROOT = Path(__file__).resolve().parents[2]


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    binary = sys.argv[2] if len(sys.argv) > 2 else str(ROOT / "target" / "release" / "ridelab")
    import json

    cli_w, py_w, cli_in, py_in = [], [], [], []

    def cli():
        t = time.perf_counter()
        out = subprocess.run([binary, "simulate", "--mount", "hpi", "--json"], capture_output=True, check=True).stdout
        cli_w.append(time.perf_counter() - t)
        cli_in.append(json.loads(out)["solver"]["wall_time_s"])

    def py():
        t = time.perf_counter()
        r = ridelab.simulate(mount="hpi")
        py_w.append(time.perf_counter() - t)
        py_in.append(r["solver"]["wall_time_s"])

    py()  # warm-up (imports, page cache)
    cli()
    cli_w.clear(), py_w.clear(), cli_in.clear(), py_in.clear()
    for i in range(rounds):
        for f in (cli, py) if i % 2 == 0 else (py, cli):
            f()
    ratios = [p / c for p, c in zip(py_w, cli_w)]
    med = statistics.median
    print(f"{rounds} rounds, 60 s hpi runs")
    print(f"CLI wall (subprocess)   median {med(cli_w)*1e3:7.1f} ms   run inside {med(cli_in)*1e3:7.1f} ms")
    print(f"Python wall (in-process) median {med(py_w)*1e3:7.1f} ms   run inside {med(py_in)*1e3:7.1f} ms")
    print(f"Python / CLI wall: median of round ratios {med(ratios):.3f} (min {min(ratios):.3f}, max {max(ratios):.3f})")
    print(f"Python wall - its run inside: median {med([w - i for w, i in zip(py_w, py_in)])*1e3:.2f} ms")


if __name__ == "__main__":
    main()
