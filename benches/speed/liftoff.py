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
   (benches/peers/c: DOPRI5 in C at rtol 1e-6, atol 1e-9), in four scopes:
   - "CPU scope": ridelab's whole process (start-up, reading the files,
     equilibrium, set-up, integration, every sink and its set-up, the
     report) against the peer's timed region (`cpu_time_s`: its
     integration with sampling, from its equilibrium state), CPU time: an
     upper bound of ridelab's side;
   - "whole process on both sides": both processes' CPU time (`getrusage`
     of the child: start-up, reading the CSV, equilibrium, integration;
     ridelab also its sinks and report);
   - "peers' scope" (benches/peers/README.md): ridelab's
     `solver.wall_time_s - timing.sink_s` (equilibrium, set-up,
     integration with sampling) against the peer's `wall_time_s`
     (integration with sampling), wall time;
   - "same scope": the peers' scope without ridelab's equilibrium
     (`timing.setup_s + timing.integration_s`: from the equilibrium state
     to the last sample, the integrator's set-up and phi-functions
     included) against the peer's `wall_time_s`, the region the peer
     times, wall time.
3. Control (issue 33): the preset with semi-active control (`--mount hpi
   --control skyhook`, 60 s) at ridelab's default (its accuracy check in
   `auto`) against the passive run (`--mount hpi`) at the default,
   whole-process CPU time, and `solver.wall_time_s`.

    python3 benches/speed/liftoff.py [--rounds 9] [--bin target/release/ridelab] [--before BIN]
        [--python PY] [--parts liftoff,bilateral,control]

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
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = sh(cmd)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return cpu, json.loads(out)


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
    ap.add_argument("--parts", default="liftoff,bilateral,control",
                    help="which of the three comparisons to run (comma-separated)")
    a = ap.parse_args()
    parts = set(a.parts.split(","))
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
    peer_both, peer_same, abs_times = [], [], []
    lift_wall = {"whole_wall": [], "before_cpu": [], "before_wall": [], "after_before_cpu": [],
                 "after_before_wall": []}
    ctl_info = None
    attempts = None
    for r in range(a.rounds):
        if "liftoff" in parts:
            liftoff_round(r, lift, dopri, a.before, whole, single, lift_wall)
            attempts = LAST_ATTEMPTS[0]
        if "bilateral" in parts:
            bilateral_round(r, bilateral, peer, peer_ratio, peer_scope, peer_both, peer_same, abs_times)
        if "control" in parts:
            ctl_info = control_round(r, controlled, passive, ctl_cpu, ctl_wall)

    def show(label, xs):
        if xs:
            print(f"{label}: median {statistics.median(xs):.2f} (range {min(xs):.2f}-{max(xs):.2f}, {len(xs)} rounds)")

    print(f"load average (1 min): {load_start:.1f} at the start, {os.getloadavg()[0]:.1f} at the end; "
          f"{os.cpu_count()} cores")
    if "liftoff" in parts:
        print("lift-off tri 20 s, attempts of the default:",
              ", ".join(f"rtol {t['rtol']:.0e} est {t.get('estimated_error', float('nan')):.1e} ({t['steps']} steps)"
                        for t in attempts) or "one run")
    show("lift-off: default (check and tightening included) / DOPRI5 rtol 1e-4, whole process", whole)
    show("lift-off: the same, whole-process wall time", lift_wall["whole_wall"])
    show("lift-off: default's last run alone / DOPRI5 rtol 1e-4 (solver.wall_time_s)", single)
    if a.before:
        show("lift-off: the --before build's default / DOPRI5 rtol 1e-4, whole process CPU", lift_wall["before_cpu"])
        show("lift-off: the --before build's default / DOPRI5 rtol 1e-4, whole-process wall time",
             lift_wall["before_wall"])
        show("lift-off: this default / the --before build's, whole process CPU", lift_wall["after_before_cpu"])
        show("lift-off: this default / the --before build's, whole-process wall time",
             lift_wall["after_before_wall"])
    show("bilateral hpi 30 s: C peer DOPRI5 / ridelab default (speed-up), CPU scope (ridelab whole process, "
         "the peer's timed region)", peer_ratio)
    show("bilateral hpi 30 s: the same, whole process on both sides, CPU", peer_both)
    show("bilateral hpi 30 s: the same, wall, the peers' scope (ridelab without its sink)", peer_scope)
    show("bilateral hpi 30 s: the same, wall, same scope (both from the equilibrium state to the last sample)",
         peer_same)
    if abs_times:
        names = ["ridelab whole-process CPU", "C whole-process CPU", "C timed-region CPU",
                 "ridelab peers' scope (wall)", "ridelab same scope (wall)", "C timed region (wall)"]
        print("bilateral medians, ms: " + ", ".join(
            f"{n} {1e3 * statistics.median(x[i] for x in abs_times):.1f}" for i, n in enumerate(names)))
    if ctl_info:
        print("control hpi 60 s: skyhook {} steps against passive {}, {} valve switches, checked {}, {} run(s)".format(
            *ctl_info))
    show("control hpi 60 s: skyhook / passive, both at the default, whole process CPU", ctl_cpu)
    show("control hpi 60 s: the same, solver.wall_time_s", ctl_wall)


LAST_ATTEMPTS = [None]


def liftoff_round(r, lift, dopri, before, whole, single, walls):
    """One round of the lift-off comparison (with `before`, another
    build's default in the same round)."""
    pair = [("default", lift), ("dopri5", dopri)]
    if before:
        pair.append(("before", [before, *lift[1:]]))
    if r % 2:
        pair.reverse()
    got = {name: timed_json_wall(cmd) for name, cmd in pair}
    (w_def, j_def, wall_def), (w_dp, j_dp, wall_dp) = got["default"], got["dopri5"]
    whole.append(w_def / w_dp)
    walls["whole_wall"].append(wall_def / wall_dp)
    if before:
        w_b, j_b, wall_b = got["before"]
        walls["before_cpu"].append(w_b / w_dp)
        walls["before_wall"].append(wall_b / wall_dp)
        walls["after_before_cpu"].append(w_def / w_b)
        walls["after_before_wall"].append(wall_def / wall_b)
        assert j_b["responses"] == j_def["responses"], "the two builds' defaults differ in their results"
    single.append(j_def["solver"]["wall_time_s"] / j_dp["solver"]["wall_time_s"])
    LAST_ATTEMPTS[0] = j_def["solver"]["accuracy"].get("attempts", [])


def bilateral_round(r, bilateral, peer, peer_ratio, peer_scope, peer_both, peer_same, abs_times):
    """One round of the bilateral comparison, in the four scopes of the module docs."""
    runs = [("ridelab", bilateral), ("peer", peer)]
    if r % 2:
        runs.reverse()
    got = {name: timed_json(cmd) for name, cmd in runs}
    (r_cpu, rj), (p_cpu, pj) = got["ridelab"], got["peer"]
    s = rj["solver"]
    tm = s["timing"]
    scope = s["wall_time_s"] - tm["sink_s"]
    same = tm["setup_s"] + tm["integration_s"]
    peer_ratio.append(pj["cpu_time_s"] / r_cpu)
    peer_both.append(p_cpu / r_cpu)
    peer_scope.append(pj["wall_time_s"] / scope)
    peer_same.append(pj["wall_time_s"] / same)
    abs_times.append((r_cpu, p_cpu, pj["cpu_time_s"], scope, same, pj["wall_time_s"]))


def control_round(r, controlled, passive, ctl_cpu, ctl_wall):
    """One round of the control comparison; returns its counters."""
    pair = [("controlled", controlled), ("passive", passive)]
    if r % 2:
        pair.reverse()
    got = {name: timed_json(cmd) for name, cmd in pair}
    (c_ctl, j_ctl), (c_pas, j_pas) = got["controlled"], got["passive"]
    ctl_cpu.append(c_ctl / c_pas)
    ctl_wall.append(j_ctl["solver"]["wall_time_s"] / j_pas["solver"]["wall_time_s"])
    s = j_ctl["solver"]
    return (s["steps"], j_pas["solver"]["steps"], s.get("valve_switches", 0),
            s["accuracy"]["checked"], len(s["accuracy"].get("attempts", [])) or 1)


if __name__ == "__main__":
    main()
