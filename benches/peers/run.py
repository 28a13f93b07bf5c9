#!/usr/bin/env python3
"""Peer comparison on identical equations (issue 7 item 2) and the peers'
work-precision (item 3): ridelab against a Python peer (scipy solve_ivp:
RK45, DOP853, LSODA, Radau; numpy and numba right-hand sides) and a C peer
(DOPRI5 as ridelab runs it), all on the exported vehicle file and one
terrain CSV. Run from the repository root:

    python3 benches/peers/run.py                 # comparison table
    python3 benches/peers/run.py --wp            # and the work-precision sweep
    python3 benches/peers/run.py --ridelab-args "--integrator X"

Everything generated goes to benches/peers/out/ (git-ignored): the venv
with the pinned requirements.txt, roller.toml, road.csv, samples, and the
tables results.md / results.csv / work_precision.{md,csv}.
"""

import argparse
import csv
import datetime
import json
import os
import resource
import shlex
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
OUT = os.path.join(HERE, "out")
RIDELAB = os.path.join(ROOT, "target", "release", "ridelab")
VPY = os.path.join(OUT, "venv", "bin", "python")


def sh(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        sys.exit(f"command failed ({r.returncode}): {' '.join(map(shlex.quote, cmd))}\n{r.stderr}")
    return r.stdout


def setup(a):
    os.makedirs(OUT, exist_ok=True)
    if not a.no_build:
        print("building ridelab (release) ...", file=sys.stderr)
        sh(["cargo", "build", "--release", "-p", "ridelab-cli"], cwd=ROOT)
    if not os.path.exists(VPY):
        print("creating the venv (pinned requirements.txt) ...", file=sys.stderr)
        sh([sys.executable, "-m", "venv", os.path.join(OUT, "venv")])
        sh([VPY, "-m", "pip", "install", "-q", "-r", os.path.join(HERE, "requirements.txt")])
    with open(os.path.join(OUT, "roller.toml"), "w") as fh:
        fh.write(sh([RIDELAB, "preset", "export", "jiao2020"]))
    length = 0.76 + 2.1 + a.speed * max(a.duration_native, a.duration_python, a.duration_numpy) + 5.0
    sh([RIDELAB, "terrain", "--length", f"{length:.2f}", "--spacing", "0.01", "--seed", str(a.seed),
        "--out", os.path.join(OUT, "road.csv")])
    return os.path.join(OUT, "roller.toml"), os.path.join(OUT, "road.csv")


def responses(vehicle):
    import tomllib

    with open(vehicle, "rb") as fh:
        doc = tomllib.load(fh)
    return [(r["name"], r["dof"], r.get("weighting")) for r in doc["response"]]


def ridelab_run(a, vehicle, road, mount, duration, rtol, atol, extra, repeats, out_dir=None, exe=RIDELAB):
    cmd = [exe, "simulate", "--vehicle", vehicle, "--mount", mount, "--terrain-csv", road,
           "--duration", repr(duration), "--speed", repr(a.speed), "--sample-rate", repr(a.sample_rate),
           "--settle", repr(a.settle), "--json"] + extra
    if rtol is not None:
        # None: ridelab's own default tolerance (the exponential integrator's
        # differs from DOPRI5's; both read --rtol/--atol since issue 15).
        cmd += ["--rtol", repr(rtol), "--atol", repr(atol)]
    if out_dir:
        # The series for the trajectory error come from one more, untimed run:
        # writing the CSV is not integration (the peers are timed without it).
        sh(cmd + ["--out", out_dir])
    best, cpu = None, float("inf")
    for _ in range(repeats):
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        d = json.loads(sh(cmd))
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = min(cpu, r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime)
        if best is None or d["solver"]["wall_time_s"] < best["solver"]["wall_time_s"]:
            best = d
    res = {k: (v["rms"], v.get("weighted_rms")) for k, v in best["responses"].items()}
    s = best["solver"]
    # The same run without its sample sink (the streaming ISO 2631-1
    # evaluation and the element levels), the scope of the peers' timing.
    sink = s.get("timing", {}).get("sink_s", float("nan"))
    return {"peer": "ridelab", "method": s.get("method", "?").split(" ")[0], "rtol": rtol, "atol": atol,
            "duration_s": duration, "steps": s["steps"], "rhs_evaluations": s["rhs_evaluations"],
            "wall_time_s": s["wall_time_s"], "without_sink_s": s["wall_time_s"] - sink, "cpu_time_s": cpu,
            "res": res, "cmd": " ".join(map(shlex.quote, cmd))}


def evaluate(samples, resp, settle):
    """Unweighted and weighted r.m.s. of a peer's samples, by `ridelab evaluate`."""
    axes = {"z_s": "seat:z"}
    cmd = [RIDELAB, "evaluate", samples, "--time-column", "t", "--stats-start", repr(settle), "--json"]
    for name, dof, w in resp:
        # The location/axis only names the channel; the weighting is the file's.
        axis = axes.get(dof, "seat:rx" if dof.startswith("theta") else "seat:ry")
        cmd += ["--channel", f"{name}={axis}"]
        if w:
            cmd += ["--weighting", f"{name}={w}"]
    d = json.loads(sh(cmd))
    return {name: (d["channels"][name]["rms"], d["channels"][name]["weighted_rms"]) for name, _, _ in resp}


def build_c(vehicle, mount):
    d = os.path.join(OUT, f"c_{mount}")
    os.makedirs(d, exist_ok=True)
    sh([sys.executable, os.path.join(HERE, "gen_header.py"), "--vehicle", vehicle, "--mount", mount,
        "--out", os.path.join(d, "params.h")])
    exe = os.path.join(d, "roller")
    flags = shlex.split(os.environ.get("PEER_CFLAGS", "-O3 -march=native -flto -ffp-contract=off"))
    sh(["gcc", *flags, "-I", d, "-I", os.path.join(HERE, "c"), os.path.join(HERE, "c", "roller.c"),
        os.path.join(HERE, "c", "dopri5.c"), "-lm", "-o", exe])
    return exe


def c_run(a, exe, road, duration, rtol, atol, repeats, tag):
    out = os.path.join(OUT, f"samples_{tag}.csv")
    d = json.loads(sh([exe, "--terrain-csv", road, "--duration", repr(duration), "--speed", repr(a.speed),
                       "--sample-rate", repr(a.sample_rate), "--rtol", repr(rtol), "--atol", repr(atol),
                       "--repeat", str(repeats), "--out", out]))
    d["samples"] = out
    return d


def py_run(a, vehicle, road, mount, duration, method, rhs, rtol, atol, tag):
    out = os.path.join(OUT, f"samples_{tag}.csv")
    d = json.loads(sh([VPY, os.path.join(HERE, "peer_py.py"), "--vehicle", vehicle, "--mount", mount,
                       "--terrain-csv", road, "--duration", repr(duration), "--speed", repr(a.speed),
                       "--sample-rate", repr(a.sample_rate), "--method", method, "--rhs", rhs,
                       "--rtol", repr(rtol), "--atol", repr(atol), "--out", out], cwd=HERE))
    d["samples"] = out
    return d


def read_series(path, resp, ridelab_out=False):
    """Response accelerations by name from a peer's samples or a ridelab --out dir."""
    with open(os.path.join(path, "timeseries.csv") if ridelab_out else path, newline="") as fh:
        rd = csv.reader(fh)
        head = next(rd)
        rows = [[float(v) for v in r] for r in rd if r]
    cols = {}
    for name, dof, _ in resp:
        key = next(h for h in head if h.startswith(dof + "_ddot_")) if ridelab_out else name
        j = head.index(key)
        cols[name] = [r[j] for r in rows]
    return [r[0] for r in rows], cols


def traj_error(t, cols, ref, settle):
    """Largest over responses of rms(a - a_ref) / rms(a_ref) over t >= settle."""
    tr, cr = ref
    worst = 0.0
    for k in cr:
        num = den = 0.0
        for i, ti in enumerate(tr):
            if ti >= settle - 1e-9:
                num += (cols[k][i] - cr[k][i]) ** 2
                den += cr[k][i] ** 2
        worst = max(worst, (num / den) ** 0.5)
    return worst


def rel_dev(res, ref):
    """Largest relative deviation over responses: (unweighted, weighted)."""
    du = max(abs(res[k][0] / ref[k][0] - 1.0) for k in ref)
    dw = max(abs(res[k][1] / ref[k][1] - 1.0) for k in ref if ref[k][1] is not None)
    return du, dw


def fmt_row(r, base):
    per = r["wall_time_s"] / r["duration_s"]
    ratio = per / (base["wall_time_s"] / base["duration_s"])
    du, dw = rel_dev(r["res"], base["res"])
    ok = "ok" if max(du, dw) <= 0.005 else "NO"
    cratio = (r["cpu_time_s"] / r["duration_s"]) / (base["cpu_time_s"] / base["duration_s"])
    return [r["peer"], r.get("mount", ""), r["method"], f"{r['rtol']:g}", f"{r['duration_s']:g}", str(r["steps"]),
            str(r["rhs_evaluations"]), f"{r['wall_time_s']:.3f}", f"{per * 1e3:.2f}", f"{ratio:.2f}",
            f"{r['cpu_time_s']:.3f}", f"{cratio:.2f}", f"{du:.1e} / {dw:.1e} {ok}"]


HEAD = ["peer", "mount", "method", "rtol", "T (s)", "steps", "RHS evals", "wall (s)", "ms per sim. s",
        "ratio to ridelab", "CPU (s)", "CPU ratio", "max rel. dev. rms / weighted rms (0.5 %)"]


def md_table(rows):
    lines = ["| " + " | ".join(HEAD) + " |", "|" + "---|" * len(HEAD)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def comparison(a, vehicle, road, resp, extra):
    rows, raw = [], []
    for mount in a.mounts:
        exe = build_c(vehicle, mount)
        base = {}
        for T in sorted({a.duration_native, a.duration_python, a.duration_numpy}):
            # ridelab at its own default tolerance (--ridelab-args may set one).
            base[T] = ridelab_run(a, vehicle, road, mount, T, None, None, extra, a.repeats)
            base[T]["mount"] = mount
            rows.append(fmt_row(base[T], base[T]))
            raw.append(base[T])
            print(" | ".join(rows[-1]), file=sys.stderr)
        jobs = [("c", "DOPRI5", None, a.duration_native)]
        jobs += [("py", m, "numba", a.duration_python) for m in a.methods]
        if mount == a.mounts[0]:
            jobs += [("py", m, "numpy", a.duration_numpy) for m in a.methods]
        for kind, method, rhs, T in jobs:
            tag = f"{mount}_{kind}_{method}_{rhs}_{T:g}"
            if kind == "c":
                r = c_run(a, exe, road, T, a.rtol, a.atol, a.repeats, tag)
            else:
                r = py_run(a, vehicle, road, mount, T, method, rhs, a.rtol, a.atol, tag)
            r["mount"] = mount
            r["res"] = evaluate(r["samples"], resp, a.settle)
            rows.append(fmt_row(r, base[T]))
            raw.append(r)
            print(" | ".join(rows[-1]), file=sys.stderr)
    return rows, raw


def work_precision(a, vehicle, road, resp, extra):
    mount, T = a.mounts[0], a.duration_wp
    rdir = os.path.join(OUT, "wp_ref")
    ref = ridelab_run(a, vehicle, road, mount, T, 1e-10, 1e-13, ["--integrator", "dopri5"] + shlex.split(a.ref_args), 1, rdir)
    ref_series = read_series(rdir, resp, ridelab_out=True)
    exe = build_c(vehicle, mount)
    pts = []

    def add(peer, method, rtol, steps, wall, res, series, without_sink=None):
        du, dw = rel_dev(res, ref["res"])
        te = traj_error(series[0], series[1], ref_series, a.settle)
        ws = "-" if without_sink is None else f"{without_sink:.3f}"
        pts.append([peer, method, f"{rtol:g}", str(steps), f"{wall:.3f}", ws, f"{du:.2e}", f"{dw:.2e}", f"{te:.2e}"])
        print(" | ".join(pts[-1]), file=sys.stderr)

    add("ridelab (reference)", "DOPRI5", 1e-10, ref["steps"], ref["wall_time_s"], ref["res"], ref_series)
    chk = py_run(a, vehicle, road, mount, T, "DOP853", "numba", 1e-11, 1e-14, "wp_check")
    add("python-numba (check)", "DOP853", 1e-11, chk["steps"], chk["wall_time_s"], evaluate(chk["samples"], resp, a.settle),
        read_series(chk["samples"], resp))
    # ridelab's exponential integrator (the default) at its default
    # tolerance, its default largest step and finer ones; its "rtol" column
    # shows the step instead.
    for inv_h in (256, 512, 1024):
        d = os.path.join(OUT, f"wp_ridelab_exp_{inv_h}")
        r = ridelab_run(a, vehicle, road, mount, T, None, None,
                        extra + ["--integrator", "exponential", "--step", repr(1.0 / inv_h)], a.repeats, d)
        du, dw = rel_dev(r["res"], ref["res"])
        te = traj_error(*read_series(d, resp, ridelab_out=True), ref_series, a.settle)
        pts.append(["ridelab", "exponential", f"h = 1/{inv_h} s", str(r["steps"]), f"{r['wall_time_s']:.3f}",
                    f"{r['without_sink_s']:.3f}", f"{du:.2e}", f"{dw:.2e}", f"{te:.2e}"])
        print(" | ".join(pts[-1]), file=sys.stderr)
    for rtol in a.wp_rtols:
        atol = rtol * 1e-3
        d = os.path.join(OUT, f"wp_ridelab_{rtol:g}")
        r = ridelab_run(a, vehicle, road, mount, T, rtol, atol, extra + ["--integrator", "dopri5"], a.repeats, d)
        add("ridelab", r["method"], rtol, r["steps"], r["wall_time_s"], r["res"], read_series(d, resp, ridelab_out=True),
            r["without_sink_s"])
        c = c_run(a, exe, road, T, rtol, atol, a.repeats, f"wp_c_{rtol:g}")
        add("c", "DOPRI5", rtol, c["steps"], c["wall_time_s"], evaluate(c["samples"], resp, a.settle),
            read_series(c["samples"], resp))
        for m in a.methods:
            p = py_run(a, vehicle, road, mount, T, m, "numba", rtol, atol, f"wp_{m}_{rtol:g}")
            add("python-numba", m, rtol, p["steps"], p["wall_time_s"], evaluate(p["samples"], resp, a.settle),
                read_series(p["samples"], resp))
    head = ["peer", "method", "rtol (atol = rtol/1000)", "steps", "wall (s)", "ridelab without its sink (s)",
            "max rel. error rms", "max rel. error weighted rms", "trajectory error"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(p) + " |" for p in pts]
    with open(os.path.join(OUT, "work_precision.csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(head)
        w.writerows(pts)
    load = os.getloadavg()
    text = (f"Work-precision, mount {mount}, {T:g} s simulated, settle {a.settle:g} s, load average {load[0]:.2f} "
            f"at the end; reference: ridelab DOPRI5 rtol 1e-10, atol 1e-13. Errors are the largest over the "
            f"responses {', '.join(r[0] for r in resp)}; trajectory error: rms(a - a_ref)/rms(a_ref) of the "
            f"sampled accelerations over t >= settle.")
    summary = wp_summary(pts, a.wp_target)
    with open(os.path.join(OUT, "work_precision.md"), "w") as fh:
        fh.write(text + "\n\n" + "\n".join(lines) + "\n\n" + summary + "\n")
    print(text + "\n\n" + "\n".join(lines) + "\n\n" + summary)


def wp_summary(pts, target):
    """Fastest sweep point of each peer/method whose weighted-rms error is <= target, and its
    time ratio to ridelab's fastest such point (of either integrator): to ridelab's whole run
    (with its streaming evaluation) and to the same run without its sample sink (the scope
    of the peers' timing: integration and sampled states)."""
    best = {}
    for peer, m, rtol, _steps, wall, ws, _du, dw, _te in pts:
        if "(" in peer or float(dw) > target:
            continue
        k = (peer, m)
        if k not in best or float(wall) < best[k][1]:
            # The exponential points carry their step in the rtol column.
            best[k] = (rtol, float(wall), float(ws) if ws != "-" else None)
    rk = sorted((k for k in best if k[0] == "ridelab"), key=lambda k: best[k][1])
    lines = [f"Fastest point with weighted-rms error <= {target:g}:", "",
             "| peer | method | rtol | wall (s) | ratio to ridelab | ratio to ridelab without its sink |",
             "|---|---|---|---|---|---|"]
    base = best[rk[0]][1] if rk else float("nan")
    base_ws = best[rk[0]][2] if rk and best[rk[0]][2] else float("nan")
    for (peer, m), (rtol, wall, _ws) in sorted(best.items(), key=lambda kv: kv[1][1]):
        lines.append(f"| {peer} | {m} | {rtol} | {wall:.3f} | {wall / base:.2f} | {wall / base_ws:.2f} |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--mounts", default="hpi", help="comma-separated mount kinds (numpy peer: first only)")
    ap.add_argument("--methods", default="RK45,DOP853,LSODA,Radau", help="solve_ivp methods")
    ap.add_argument("--duration-native", type=float, default=60.0, help="s simulated: ridelab and C")
    ap.add_argument("--duration-python", type=float, default=10.0, help="s simulated: Python with numba")
    ap.add_argument("--duration-numpy", type=float, default=10.0, help="s simulated: Python with numpy")
    ap.add_argument("--duration-wp", type=float, default=10.0, help="s simulated: work-precision")
    ap.add_argument("--settle", type=float, default=5.0, help="statistics start, s")
    ap.add_argument("--speed", type=float, default=0.83, help="m/s")
    ap.add_argument("--sample-rate", type=float, default=512.0, help="Hz")
    ap.add_argument("--rtol", type=float, default=1e-6)
    ap.add_argument("--atol", type=float, default=1e-9)
    ap.add_argument("--seed", type=int, default=1, help="terrain seed")
    ap.add_argument("--repeats", type=int, default=3, help="best of N for ridelab and C")
    ap.add_argument("--ridelab-args", default="", help="extra `ridelab simulate` options, e.g. \"--integrator X\"")
    ap.add_argument("--ref-args", default="", help="extra options for the work-precision reference run")
    ap.add_argument("--wp", action="store_true", help="also run the work-precision sweep")
    ap.add_argument("--wp-only", action="store_true", help="only the work-precision sweep")
    ap.add_argument("--wp-rtols", default="1e-3,1e-4,1e-5,1e-6,1e-7,1e-8")
    ap.add_argument("--wp-target", type=float, default=1e-4, help="accuracy target, relative weighted rms")
    ap.add_argument("--no-build", action="store_true", help="use the existing target/release/ridelab")
    a = ap.parse_args()
    a.mounts = a.mounts.split(",")
    a.methods = a.methods.split(",")
    a.wp_rtols = [float(x) for x in a.wp_rtols.split(",")]
    extra = shlex.split(a.ridelab_args)
    vehicle, road = setup(a)
    resp = responses(vehicle)
    load = os.getloadavg()
    stamp = (f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC, load average "
             f"{load[0]:.2f} at start, {os.cpu_count()} CPUs")
    if not a.wp_only:
        rows, raw = comparison(a, vehicle, road, resp, extra)
        head = (f"Peer comparison, {stamp}; rtol {a.rtol:g}, atol {a.atol:g}, {a.sample_rate:g} Hz, settle "
                f"{a.settle:g} s, terrain seed {a.seed}; ridelab options: `{a.ridelab_args}`. Deviation against "
                f"ridelab at the same duration; wall time of ridelab and C: best of {a.repeats}. CPU: ridelab's whole "
                f"process (start-up, file reading and evaluation included), the peers' timed region.")
        text = head + "\n\n" + md_table(rows) + "\n"
        with open(os.path.join(OUT, "results.md"), "w") as fh:
            fh.write(text)
        with open(os.path.join(OUT, "results.csv"), "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(HEAD)
            w.writerows(rows)
        with open(os.path.join(OUT, "results.json"), "w") as fh:
            json.dump(raw, fh, indent=1)
        print(text)
    if a.wp or a.wp_only:
        work_precision(a, vehicle, road, resp, extra)


if __name__ == "__main__":
    main()
