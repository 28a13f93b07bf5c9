#!/usr/bin/env bash
# Builds the ridelab-report demo (synthetic report for the five mounts) and
# screenshots its report.html in headless Chromium.
#
# Usage: tools/report/demo.sh [OUTDIR]   (default: a new temporary directory)
# Prints the paths of the report and the screenshot (OUTDIR/report.png).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out=${1:-$(mktemp -d)}
mkdir -p "$out"
(cd "$root" && cargo run -q -p ridelab-report --example demo -- "$out")
"$here/screenshot.sh" "$out/report.html" "$out/report.png" "${SCREENSHOT_SIZE:-1280,2400}"
