#!/usr/bin/env bash
# The HUD's cost per frame (issue 15: "the HUD never slows a frame by more than 1 ms"), run on
# demand under a virtual X server (Xvfb, Mesa llvmpipe, as the window tests):
#   tests/bench/bench_hud.sh BIN_DIR [k10-bench-hud options, e.g. --size 1920x1080]
# Prints the milliseconds per frame the HUD adds, its GL work counted, drawn directly on every
# frame vs cached in a texture, and cached with the pointer moving over it.
set -u
bin=$(cd "$1" && pwd)
shift
command -v Xvfb > /dev/null || { echo "Xvfb is missing (deploy/setup.sh installs xvfb)" >&2; exit 77; }
work=$(mktemp -d "${TMPDIR:-/tmp}/k10-bench-hud.XXXXXX")
Xvfb -displayfd 3 -screen 0 1920x1080x24 -nolisten tcp 3> "$work/display-number" \
    > "$work/xvfb.log" 2>&1 &
xvfb=$!
trap 'kill $xvfb 2> /dev/null; wait $xvfb 2> /dev/null; rm -rf "$work"' EXIT
for ((i = 0; i < 250; i++)); do [ -s "$work/display-number" ] && break; sleep 0.02; done
[ -s "$work/display-number" ] || { echo "Xvfb did not start" >&2; exit 1; }
DISPLAY=:$(cat "$work/display-number") "$bin/k10-bench-hud" "$@"
