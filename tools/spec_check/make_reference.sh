#!/usr/bin/env bash
# Regenerates reference_results.json (run from anywhere; works in this directory).
# Takes about 25 min on 2 cores (the five 60 s runs and the Radau cross-checks dominate).
# Requires: python3 -m pip install --quiet numpy scipy
set -euo pipefail
cd "$(dirname "$0")"
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
JOBS=${JOBS:-2}

# label|command (commands are run in tools/spec_check/)
cat > "$OUT/commands.txt" <<'CMDS'
terrain|python3 roller11.py --make-terrain terrain_seed1.csv --length 60 --seed 1
equilibria_flat|python3 roller11.py --equilibrium-all --modal --json
equilibria_csv|python3 roller11.py --equilibrium-all --modal --terrain-csv terrain_seed1.csv --json
flat_tri|python3 roller11.py --mount tri --duration 10 --settle 2 --drum-frequency 35 --speed 0.83 --json
flat_pi|python3 roller11.py --mount pi --duration 10 --settle 2 --drum-frequency 35 --speed 0.83 --json
flat_hi|python3 roller11.py --mount hi --duration 10 --settle 2 --drum-frequency 35 --speed 0.83 --json
flat_ahi|python3 roller11.py --mount ahi --duration 10 --settle 2 --drum-frequency 35 --speed 0.83 --json
flat_hpi|python3 roller11.py --mount hpi --duration 10 --settle 2 --drum-frequency 35 --speed 0.83 --json
csv_tri|python3 roller11.py --mount tri --duration 10 --settle 2 --drum-frequency 35 --speed 0.83 --terrain-csv terrain_seed1.csv --json
csv_pi|python3 roller11.py --mount pi --duration 10 --settle 2 --drum-frequency 35 --speed 0.83 --terrain-csv terrain_seed1.csv --json
csv_hi|python3 roller11.py --mount hi --duration 10 --settle 2 --drum-frequency 35 --speed 0.83 --terrain-csv terrain_seed1.csv --json
csv_ahi|python3 roller11.py --mount ahi --duration 10 --settle 2 --drum-frequency 35 --speed 0.83 --terrain-csv terrain_seed1.csv --json
csv_hpi|python3 roller11.py --mount hpi --duration 10 --settle 2 --drum-frequency 35 --speed 0.83 --terrain-csv terrain_seed1.csv --json
long_csv_tri|python3 roller11.py --mount tri --duration 60 --settle 5 --terrain-csv terrain_seed1.csv --json
long_csv_pi|python3 roller11.py --mount pi --duration 60 --settle 5 --terrain-csv terrain_seed1.csv --json
long_csv_hi|python3 roller11.py --mount hi --duration 60 --settle 5 --terrain-csv terrain_seed1.csv --json
long_csv_ahi|python3 roller11.py --mount ahi --duration 60 --settle 5 --terrain-csv terrain_seed1.csv --json
long_csv_hpi|python3 roller11.py --mount hpi --duration 60 --settle 5 --terrain-csv terrain_seed1.csv --json
self_test|python3 roller11.py --self-test --terrain-csv terrain_seed1.csv
xcheck_flat_tri_radau|python3 roller11.py --mount tri --duration 10 --settle 2 --method Radau --rtol 1e-10 --atol 1e-12 --json
xcheck_flat_hpi_radau|python3 roller11.py --mount hpi --duration 10 --settle 2 --method Radau --rtol 1e-10 --atol 1e-12 --json
xcheck_csv_hpi_radau|python3 roller11.py --mount hpi --duration 10 --settle 2 --terrain-csv terrain_seed1.csv --method Radau --rtol 1e-10 --atol 1e-12 --json
xcheck_flat_tri_dop853_loose|python3 roller11.py --mount tri --duration 10 --settle 2 --method DOP853 --rtol 1e-10 --atol 1e-12 --json
xcheck_csv_tri_dop853_loose|python3 roller11.py --mount tri --duration 10 --settle 2 --terrain-csv terrain_seed1.csv --method DOP853 --rtol 1e-10 --atol 1e-12 --json
CMDS

# the terrain must exist before the other runs
head -n1 "$OUT/commands.txt" | cut -d'|' -f2 | bash > "$OUT/terrain.json"
tail -n +2 "$OUT/commands.txt" | while IFS='|' read -r label cmd; do
  printf '%s\0%s\0' "$label" "$cmd"
done | xargs -0 -n2 -P "$JOBS" bash -c 'eval "$1" > "'"$OUT"'/$0.json"'

python3 collect.py "$OUT" > reference_results.json
echo "wrote $(pwd)/reference_results.json" >&2
