#!/usr/bin/env python3
"""Print the drum's operating-mode map of a two-parameter sweep as text.

Reads the points.jsonl of a `ridelab study` sweep whose points hold
`drum_mode` (examples/studies/drum_mode_map.toml) and prints one row per
value of the second parameter, one column per value of the first:
C contact, U partial uplift, D double jump, P periodic (3 to 8 cycles),
R rocking, X chaotic, ? failed.

    python3 tools/mode_map.py mode_map/points.jsonl
"""
import json
import sys

LETTER = {"contact": "C", "partial_uplift": "U", "double_jump": "D", "rocking": "R", "chaotic": "X",
          "periodic": "P"}


def main(path):
    with open(path) as f:
        points = [json.loads(line) for line in f if line.strip()]
    if not points:
        sys.exit(f"{path}: no points")
    names = list(points[0]["parameters"])
    if len(names) != 2:
        sys.exit(f"{path}: a mode map needs a sweep of two parameters, got {names}")
    xs = sorted({p["parameters"][names[0]] for p in points})
    ys = sorted({p["parameters"][names[1]] for p in points})
    cell = {(p["parameters"][names[0]], p["parameters"][names[1]]): p for p in points}
    print(f"columns: {names[0]} from {xs[0]:g} to {xs[-1]:g} ({len(xs)} values)")
    print(f"rows:    {names[1]} from {ys[-1]:g} (top) to {ys[0]:g} ({len(ys)} values)")
    print("C contact, U partial uplift, D double jump, P periodic, R rocking, X chaotic")
    for y in reversed(ys):
        row = ""
        for x in xs:
            p = cell.get((x, y))
            row += LETTER.get(p.get("drum_mode"), "?") if p and p["status"] == "ok" else "?"
        print(f"{y:>10.4g} {row}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
