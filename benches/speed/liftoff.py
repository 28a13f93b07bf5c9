"""The default's cost at its accuracy target, as ratios measured in one run
(interleaved rounds, so that a shared host's drift affects both sides of
each ratio alike):

1. Lift-off: the preset with drum lift-off (`--mount tri --soil-contact
   unilateral --duration 20`, its own terrain). ridelab's default (which
   checks the run and tightens its tolerance until the check is within the
   0.5 % target, docs/accuracy.md) against DOPRI5 at rtol 1e-4, atol 1e-7
   without the check, whole-process CPU time; and the default's last
   attempt alone (`solver.wall_time_s`, the run at the tolerance it
   settled on) against DOPRI5's `solver.wall_time_s` (wall: noisy on a
   shared host); and whole-process wall time, the same pair (the default
   makes two of its check's runs at a time on a second thread where one is
   free, so its wall time and its CPU time are different claims). With
   `--before BIN`, the default of another build (e.g. main's) is measured
   in the same rounds, against the same DOPRI5 runs and against this one.
2. Bilateral: the preset (`--mount hpi`, 30 s, the peers' terrain CSV)
   at ridelab's default against the compiled explicit peer
   (benches/peers/c: DOPRI5 in C at rtol 1e-6, atol 1e-9): CPU time,
   ridelab's whole process (an upper bound) against the peer's timed
   region (`cpu_time_s`); and in the peers' scope (benches/peers/README.md),
   ridelab's `solver.wall_time_s - timing.sink_s` against the peer's
   `wall_time_s`.
3. Control (issue 33): the preset with semi-active control (`--mount hpi
   --control skyhook`, 60 s) at ridelab's default (its accuracy check in
   `auto`) against the passive run (`--mount hpi`) at the default,
   whole-process CPU time, and `solver.wall_time_s`.

    python3 benches/speed/liftoff.py [--rounds 9] [--bin target/release/ridelab] [--before BIN] [--python PY]

Builds the C peer under benches/peers/out/ (git-ignored). Prints the
medians and ranges of the per-round ratios.
"""

import argparse
import json
import os
import resource
import shlex
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PEERS = os.path.join(ROOT, "benches", "peers")
OUT = os.path.join(PEERS, "out", "liftoff_bench")


def sh(cmd):
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


def timed_json(cmd):
    """The command's whole-process CPU time (user + system, s: on a shared
    host wall time depends on what else runs) and its JSON output."""
    return timed_json_wall(cmd)[:2]


def timed_json_wall(cmd):
    """As timed_json, with the whole process's wall time (s) too."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    out = sh(cmd)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return cpu, json.loads(out), wall


def build_peer(ridelab, python):
    os.makedirs(OUT, exist_ok=True)
    vehicle = os.path.join(OUT, "roller.toml")
    with open(vehicle, "w") as fh:
        fh.write(sh([ridelab, "preset", "export", "jiao2020"]))
    road = os.path.join(OUT, "road.csv")
    # 30 s at 0.83 m/s, the track's wheelbase and a margin (as benches/peers/run.py).
    sh([ridelab, "terrain", "--length", f"{0.76 + 2.1 + 0.83 * 30 + 5.0:.2f}", "--spacing", "0.01",
        "--seed", "1", "--out", road])
    sh([python, os.path.join(PEERS, "gen_header.py"), "--vehicle", vehicle, "--mount", "hpi",
        "--out", os.path.join(OUT, "params.h")])
    exe = os.path.join(OUT, "roller")
    flags = shlex.split(os.environ.get("PEER_CFLAGS", "-O3 -march=native -flto -ffp-contract=off"))
    sh(["gcc", *flags, "-I", OUT, "-I", os.path.join(PEERS, "c"), os.path.join(PEERS, "c", "roller.c"),
        os.path.join(PEERS, "c", "dopri5.c"), "-lm", "-o", exe])
    return vehicle, road, exe


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rounds", type=int, default=9)
    ap.add_argument("--bin", default=os.path.join(ROOT, "target", "release", "ridelab"))
    ap.add_argument("--before", help="another build's ridelab, whose lift-off default is measured in the same rounds")
    ap.add_argument("--python", default=sys.executable,
                    help="a Python with numpy, for benches/peers/gen_header.py (e.g. benches/peers/out/venv/bin/python)")
    a = ap.parse_args()
    vehicle, road, exe = build_peer(a.bin, a.python)
    load_start = os.getloadavg()[0]
    lift = [a.bin, "simulate", "--mount", "tri", "--soil-contact", "unilateral", "--duration", "20", "--json"]
    dopri = lift + ["--integrator", "dopri5", "--rtol", "1e-4", "--atol", "1e-7", "--accuracy-check", "off"]
    bilateral = [a.bin, "simulate", "--vehicle", vehicle, "--mount", "hpi", "--terrain-csv", road,
                 "--duration", "30", "--json"]
    peer = [exe, "--terrain-csv", road, "--duration", "30", "--speed", "0.83", "--sample-rate", "512",
            "--rtol", "1e-6", "--atol", "1e-9", "--repeat", "1"]
    controlled = [a.bin, "simulate", "--mount", "hpi", "--control", "skyhook", "--json"]
    passive = [a.bin, "simulate", "--mount", "hpi", "--json"]
    whole, single, peer_ratio, peer_scope, ctl_cpu, ctl_wall = [], [], [], [], [], []
    whole_wall, before_cpu, before_wall, after_before_cpu, after_before_wall = [], [], [], [], []
    ctl_info = None
    attempts = None
    for r in range(a.rounds):
        pair = [("default", lift), ("dopri5", dopri)]
        if a.before:
            pair.append(("before", [a.before, *lift[1:]]))
        if r % 2:
            pair.reverse()
        got = {name: timed_json_wall(cmd) for name, cmd in pair}
        (w_def, j_def, wall_def), (w_dp, j_dp, wall_dp) = got["default"], got["dopri5"]
        whole.append(w_def / w_dp)
        whole_wall.append(wall_def / wall_dp)
        single.append(j_def["solver"]["wall_time_s"] / j_dp["solver"]["wall_time_s"])
        attempts = j_def["solver"]["accuracy"].get("attempts", [])
        if a.before:
            w_b, j_b, wall_b = got["before"]
            before_cpu.append(w_b / w_dp)
            before_wall.append(wall_b / wall_dp)
            after_before_cpu.append(w_def / w_b)
            after_before_wall.append(wall_def / wall_b)
            assert j_b["responses"] == j_def["responses"], "the two builds' defaults differ in their results"
        runs = [("ridelab", bilateral), ("peer", peer)]
        if r % 2:
            runs.reverse()
        t, scope = {}, {}
        for name, cmd in runs:
            cpu, j = timed_json(cmd)
            # The peers' scope (benches/peers/README.md): ridelab's run
            # without its sink against the peer's integration, wall time.
            s = j["solver"] if name == "ridelab" else j
            scope[name] = s["wall_time_s"] - s["timing"]["sink_s"] if name == "ridelab" else s["wall_time_s"]
            # ridelab: the whole process (start-up, equilibrium, files and
            # the ISO 2631-1 evaluation included: an upper bound); the peer:
            # its timed region's CPU time.
            t[name] = cpu if name == "ridelab" else j["cpu_time_s"]
        peer_ratio.append(t["peer"] / t["ridelab"])
        peer_scope.append(scope["peer"] / scope["ridelab"])
        pair = [("controlled", controlled), ("passive", passive)]
        if r % 2:
            pair.reverse()
        got = {name: timed_json(cmd) for name, cmd in pair}
        (c_ctl, j_ctl), (c_pas, j_pas) = got["controlled"], got["passive"]
        ctl_cpu.append(c_ctl / c_pas)
        ctl_wall.append(j_ctl["solver"]["wall_time_s"] / j_pas["solver"]["wall_time_s"])
        s = j_ctl["solver"]
        ctl_info = (s["steps"], j_pas["solver"]["steps"], s.get("valve_switches", 0),
                    s["accuracy"]["checked"], len(s["accuracy"].get("attempts", [])) or 1)

    def show(label, xs):
        print(f"{label}: median {statistics.median(xs):.2f} (range {min(xs):.2f}-{max(xs):.2f}, {len(xs)} rounds)")

    print(f"load average (1 min): {load_start:.1f} at the start, {os.getloadavg()[0]:.1f} at the end; "
          f"{os.cpu_count()} cores")
    print("lift-off tri 20 s, attempts of the default:",
          ", ".join(f"rtol {t['rtol']:.0e} est {t.get('estimated_error', float('nan')):.1e} ({t['steps']} steps)"
                    for t in attempts) or "one run")
    show("lift-off: default (check and tightening included) / DOPRI5 rtol 1e-4, whole process", whole)
    show("lift-off: the same, whole-process wall time", whole_wall)
    show("lift-off: default's last run alone / DOPRI5 rtol 1e-4 (solver.wall_time_s)", single)
    if a.before:
        show("lift-off: the --before build's default / DOPRI5 rtol 1e-4, whole process CPU", before_cpu)
        show("lift-off: the --before build's default / DOPRI5 rtol 1e-4, whole-process wall time", before_wall)
        show("lift-off: this default / the --before build's, whole process CPU", after_before_cpu)
        show("lift-off: this default / the --before build's, whole-process wall time", after_before_wall)
    show("bilateral hpi 30 s: C peer DOPRI5 / ridelab default (speed-up), CPU, ridelab whole process", peer_ratio)
    show("bilateral hpi 30 s: the same, wall, the peers' scope (ridelab without its sink)", peer_scope)
    print("control hpi 60 s: skyhook {} steps against passive {}, {} valve switches, checked {}, {} run(s)".format(*ctl_info))
    show("control hpi 60 s: skyhook / passive, both at the default, whole process CPU", ctl_cpu)
    show("control hpi 60 s: the same, solver.wall_time_s", ctl_wall)


if __name__ == "__main__":
    main()
