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


def read_points(path):
    """The points of a study's journal, as `ridelab study --resume` reads
    it: a whole line that is not JSON is an error naming the line; an
    unterminated last line (a study killed, or still running, while it
    wrote it) is left out with a note."""
    with open(path, "rb") as f:
        data = f.read()
    lines = data.split(b"\n")
    torn = lines.pop()  # after the last newline: empty, or a torn line
    if torn.strip():
        print(f"note: {path}: line {len(lines) + 1} is cut short (a write interrupted); left out", file=sys.stderr)
    points = []
    for n, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            points.append(json.loads(line))
        except ValueError as e:
            sys.exit(f"{path}: line {n}: not a point: {e}")
    return points


def main(path):
    points = read_points(path)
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
