#!/usr/bin/env python3
"""Merge the per-command JSON outputs of make_reference.sh into one file.

usage: python3 collect.py OUTDIR > reference_results.json
"""
import datetime
import json
import os
import platform
import sys

import numpy
import scipy

MOUNTS = ("tri", "pi", "hi", "ahi", "hpi")


def load(d, label):
    with open(os.path.join(d, label + ".json")) as f:
        return json.load(f)


def run_summary(r):
    return dict(rms=r["rms"], n_samples_used=r["n_samples_used"], samples_total=r["samples_total"],
                solver={k: r["solver"][k] for k in ("method", "rtol", "atol", "nfev", "njev", "nlu", "steps")},
                wall_time_s=r["solver"]["wall_time_s"], diagnostics=r["diagnostics"],
                modes_hz=r["modes_hz"], final_state=r["final_state"])


def main():
    d = sys.argv[1]
    cmds = []
    with open(os.path.join(d, "commands.txt")) as f:
        for line in f:
            if line.strip():
                label, cmd = line.rstrip("\n").split("|", 1)
                cmds.append((label, cmd))
    out = dict(
        description="Oracle values from tools/spec_check/roller11.py, an independent Python "
                    "implementation of roller-11dof.md. Commands are run in tools/spec_check/.",
        generated_utc=datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        environment=dict(python=platform.python_version(), numpy=numpy.__version__, scipy=scipy.__version__),
        commands={label: cmd for label, cmd in cmds},
        conventions=dict(
            state_order="q[11] in spec DOF order, q_dot[11], then (HPI/PI only) v1,v1_dot,...,v4,v4_dot "
                        "(mounts 1 FL, 2 FR, 3 RL, 4 RR), s_kv_L, s_kv_R, u_L, u_R",
            rms="unweighted sqrt(mean(a^2)) over samples t_k = k/512 with settle <= t_k <= T, mean not removed",
            accelerations="z_s'' (m/s^2), phi_c'' and theta_c'' (rad/s^2) from the equations of motion at the sampled states",
            terrain_csv="terrain_seed1.csv (x_m,left_m,right_m; dx 0.02 m; 0..60 m), linear interpolation",
        ),
    )
    eqf = load(d, "equilibria_flat")["equilibria"]
    eqc = load(d, "equilibria_csv")["equilibria"]
    out["equilibrium_flat"] = {k: dict(equilibrium=v["equilibrium"], internal=v["internal"],
                                       static_forces=v["static_forces"], newton=v["newton"])
                               for k, v in eqf.items()}
    out["equilibrium_flat_tri_vs_spec"] = dict(rows=eqf["tri"]["spec_comparison"],
                                               max_rel_diff=eqf["tri"]["spec_max_rel_diff"])
    out["equilibrium_csv"] = {k: dict(equilibrium=v["equilibrium"], internal=v["internal"],
                                      newton=v["newton"]) for k, v in eqc.items()}
    out["modal_tri_flat"] = dict(modes=eqf["tri"]["modes"], real_eigenvalues=eqf["tri"]["real_eigenvalues"],
                                 spec_modes_hz=eqf["tri"]["spec_modes_hz"])
    out["run_a_flat_35Hz_10s_settle2"] = {m: run_summary(load(d, "flat_" + m)) for m in MOUNTS}
    out["run_b_csv_seed1_35Hz_10s_settle2"] = {m: run_summary(load(d, "csv_" + m)) for m in MOUNTS}
    if os.path.exists(os.path.join(d, "long_csv_tri.json")):
        out["run_c_csv_seed1_35Hz_60s_settle5"] = {m: run_summary(load(d, "long_csv_" + m)) for m in MOUNTS}
    if os.path.exists(os.path.join(d, "self_test.json")):
        out["self_test"] = load(d, "self_test")
    xc = {}
    for label, _ in cmds:
        if label.startswith("xcheck_"):
            r = load(d, label)
            base = "run_a_flat_35Hz_10s_settle2" if "_flat_" in label else "run_b_csv_seed1_35Hz_10s_settle2"
            ref = out[base][r["mount"]]["rms"]
            xc[label] = dict(rms=r["rms"], solver={k: r["solver"][k] for k in ("method", "rtol", "atol", "nfev", "njev", "steps")},
                             wall_time_s=r["solver"]["wall_time_s"],
                             rel_diff_vs_reference={k: abs(r["rms"][k] - ref[k]) / abs(ref[k]) for k in ref})
    out["solver_cross_checks"] = xc
    json.dump(out, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
