#!/usr/bin/env bash
# Renders an HTML (or SVG) file in headless Chromium, offline, and writes a PNG
# screenshot. Installs Debian's chromium if it is missing.
#
# Usage: tools/report/screenshot.sh INPUT.html OUTPUT.png [WIDTH,HEIGHT]
#   WIDTH,HEIGHT defaults to 1280,2400 (the window, i.e. the screenshot size).
#
# The browser gets a throw-away profile and every background network feature
# off; the page itself must need no network (ridelab reports do not).
set -euo pipefail

if [ $# -lt 2 ]; then
    echo "usage: $0 INPUT.html OUTPUT.png [WIDTH,HEIGHT]" >&2
    exit 2
fi
input=$1
output=$2
size=${3:-1280,2400}

if [ ! -f "$input" ]; then
    echo "error: no such file: $input" >&2
    exit 1
fi

browser=""
for b in chromium chromium-browser; do
    if command -v "$b" >/dev/null 2>&1; then browser=$b; break; fi
done
if [ -z "$browser" ]; then
    echo "installing chromium (Debian package)..." >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >/dev/null
    apt-get install -y -qq chromium >/dev/null
    browser=chromium
fi

abs_in=$(cd "$(dirname "$input")" && pwd)/$(basename "$input")
mkdir -p "$(dirname "$output")"
abs_out=$(cd "$(dirname "$output")" && pwd)/$(basename "$output")
profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT

"$browser" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --disable-dev-shm-usage --hide-scrollbars \
    --user-data-dir="$profile" --window-size="$size" \
    --screenshot="$abs_out" "file://$abs_in" >"$profile/chromium.log" 2>&1 || {
    echo "error: chromium failed; its log:" >&2
    cat "$profile/chromium.log" >&2
    exit 1
}
if [ ! -s "$abs_out" ]; then
    echo "error: no screenshot written to $abs_out; chromium log:" >&2
    cat "$profile/chromium.log" >&2
    exit 1
fi
echo "$abs_out"
