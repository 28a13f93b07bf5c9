"""One peer point against ridelab, interleaved: rounds of (ridelab best of N,
a Python peer once, the C peer best of N), so that a host whose speed drifts
between runs (the project's machine is shared) affects both sides of each
ratio alike. Uses the files and helpers of `run.py` (run that once first:
it builds the C peer, exports the preset and writes the terrain).

    python3 benches/peers/interleave.py [--rounds 4] [--mount hpi]
        [--step 0.00390625] [--method LSODA] [--rtol 5e-4] [--duration 60]
        [--baseline PATH]

Prints one line per round and the median ratios of the peer's time to
ridelab's `solver.wall_time_s` and to the same without its sample sink
(`timing.sink_s`: the streaming ISO 2631-1 evaluation and element levels,
outside the scope of the peers' timing). `--baseline PATH`: another
ridelab binary (an earlier build) timed the same way in every round, and
its time as a ratio to this build's.
"""

import argparse
import os
import statistics
import types

import run as peers


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rounds", type=int, default=4)
    ap.add_argument("--mount", default="hpi")
    ap.add_argument("--step", type=float, default=1.0 / 256.0, help="ridelab's exponential step, s")
    ap.add_argument("--method", default="LSODA", help="solve_ivp method of the numba peer")
    ap.add_argument("--rtol", type=float, default=5e-4, help="the Python and C peers' rtol (atol = rtol/1000)")
    ap.add_argument("--duration", type=float, default=60.0, help="s simulated")
    ap.add_argument("--repeats", type=int, default=5, help="best of N for ridelab and C")
    ap.add_argument("--baseline", help="another ridelab binary to time in every round")
    a = ap.parse_args()
    run_args = types.SimpleNamespace(speed=0.83, sample_rate=512.0, settle=5.0)
    vehicle = os.path.join(peers.OUT, "roller.toml")
    road = os.path.join(peers.OUT, "road.csv")
    if not (os.path.exists(vehicle) and os.path.exists(road)):
        raise SystemExit("run benches/peers/run.py once first (it writes out/roller.toml and out/road.csv)")
    c_exe = peers.build_c(vehicle, a.mount)
    rows, base = [], []
    for k in range(a.rounds):
        # ridelab at its defaults (tolerance and accuracy check), its largest step --step.
        r = peers.ridelab_run(run_args, vehicle, road, a.mount, a.duration, None, None,
                              ["--integrator", "exponential", "--step", repr(a.step)], a.repeats)
        p = peers.py_run(run_args, vehicle, road, a.mount, a.duration, a.method, "numba", a.rtol, a.rtol * 1e-3,
                         f"interleave_{k}")
        c = peers.c_run(run_args, c_exe, road, a.duration, a.rtol, a.rtol * 1e-3, a.repeats, f"interleave_c_{k}")
        rows.append((r["wall_time_s"], r["without_sink_s"], p["wall_time_s"], c["wall_time_s"]))
        if a.baseline:
            b = peers.ridelab_run(run_args, vehicle, road, a.mount, a.duration, None, None,
                                  ["--integrator", "exponential", "--step", repr(a.step)], a.repeats,
                                  exe=a.baseline)
            base.append((b["wall_time_s"] / r["wall_time_s"], b["without_sink_s"] / r["without_sink_s"]))
            print(f"round {k}: baseline {b['wall_time_s']:.4f} s (without its sink {b['without_sink_s']:.4f} s), "
                  f"{base[-1][0]:.3f}x this build's time ({base[-1][1]:.3f}x without the sinks)", flush=True)
        w, ws, pw, cw = rows[-1]
        print(f"round {k}: ridelab {w:.4f} s (without its sink {ws:.4f} s), {a.method} {pw:.3f} s, "
              f"C DOPRI5 {cw:.4f} s: {a.method}/ridelab {pw / w:.1f}, without sink {pw / ws:.1f}, "
              f"C/ridelab {cw / w:.2f}", flush=True)
    med = lambda f: statistics.median(f(x) for x in rows)
    print(f"median ratios: {a.method}/ridelab {med(lambda x: x[2] / x[0]):.1f}, without sink "
          f"{med(lambda x: x[2] / x[1]):.1f}; C/ridelab {med(lambda x: x[3] / x[0]):.2f}; "
          f"load average {os.getloadavg()[0]:.2f}")
    if base:
        print(f"baseline/this build: median {statistics.median(x[0] for x in base):.3f} "
              f"({statistics.median(x[1] for x in base):.3f} without the sinks)")


if __name__ == "__main__":
    main()
