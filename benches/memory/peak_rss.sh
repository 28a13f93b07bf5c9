#!/usr/bin/env bash
# Peak resident memory of a preset run (`ridelab simulate`, default preset
# jiao2020) against its simulated duration: 10 min, 1 h and 8 h (an
# operator's day) by default, each as a ratio to the first.
#
#   benches/memory/peak_rss.sh [DURATION_S ...]
#
# Uses the release binary (RIDELAB, default target/release/ridelab; build it
# with `cargo build --release -p ridelab-cli`) and GNU time's "Maximum
# resident set size" (/usr/bin/time -v). The 8 h run takes about 30 s of CPU.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
bin="${RIDELAB:-$root/target/release/ridelab}"
durations=("$@")
[ ${#durations[@]} -gt 0 ] || durations=(600 3600 28800)
[ -x "$bin" ] || { echo "no binary at $bin: cargo build --release -p ridelab-cli" >&2; exit 1; }
[ -x /usr/bin/time ] || { echo "needs GNU time at /usr/bin/time" >&2; exit 1; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
printf '%12s %14s %12s %10s\n' "duration_s" "peak_rss_MB" "wall_s" "ratio"
first=""
for d in "${durations[@]}"; do
    /usr/bin/time -v "$bin" simulate --duration "$d" --json >"$tmp/out.json" 2>"$tmp/time.txt"
    kb=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$tmp/time.txt")
    wall=$(python3 -c "import json,sys; print(round(json.load(open(sys.argv[1]))['solver']['wall_time_s'], 2))" "$tmp/out.json")
    [ -n "$first" ] || first="$kb"
    # GNU time reports KiB; MB are 10^6 bytes.
    awk -v d="$d" -v kb="$kb" -v w="$wall" -v f="$first" 'BEGIN { printf "%12s %14.1f %12s %10.2f\n", d, kb * 1.024 / 1000, w, kb / f }'
done
