"""Two ridelab builds against each other on the default runs, in the same
rounds: `ridelab simulate --json` (the preset, 60 s) and `ridelab compare`
(the main job), each round alternating which build goes first so that a
host whose speed drifts (a shared machine) affects both alike.

    python3 benches/speed/ab.py OLD_BIN NEW_BIN [--rounds 15] [--command "simulate ..."]...
        [--cpu]

`--command` adds a command line (ridelab's arguments, split on spaces)
timed the same way, with the full number of rounds; `--cpu` times each
run's whole-process CPU time (user + system) instead of its wall time.

Prints, per command, both builds' median whole-process wall time and the
median (and range) of the per-round ratios NEW/OLD: the figure to read.
"""

import argparse
import resource
import statistics
import subprocess
import time

CPU = [False]


def wall(binary, args):
    """The run's wall time, or its whole-process CPU time with `--cpu`, s."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run([binary] + args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    elapsed = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if CPU[0]:
        return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return elapsed


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--rounds", type=int, default=15)
    ap.add_argument("--command", action="append", default=[], help="another command line to time")
    ap.add_argument("--cpu", action="store_true", help="whole-process CPU time instead of wall time")
    a = ap.parse_args()
    CPU[0] = a.cpu
    commands = [(["simulate", "--json"], a.rounds), (["compare"], max(2, a.rounds // 2))]
    commands += [(c.split(), a.rounds) for c in a.command]
    for args, rounds in commands:
        old, new, ratios = [], [], []
        for r in range(rounds):
            first, second = ((a.old, old), (a.new, new)) if r % 2 == 0 else ((a.new, new), (a.old, old))
            for binary, times in (first, second):
                times.append(wall(binary, args))
            ratios.append(new[-1] / old[-1])
        print(
            f"{' '.join(args)}: old {statistics.median(old):.3f} s, new {statistics.median(new):.3f} s, "
            f"new/old {statistics.median(ratios):.3f} (range {min(ratios):.3f}-{max(ratios):.3f}, {rounds} rounds)"
        )


if __name__ == "__main__":
    main()
