#!/usr/bin/env bash
# Server + 3 clients + headless display, 8 orbit frames at 256x256 of synth:torus: every frame is
# identical, pixel for pixel, to k10-render of the same view and level.
source "$(dirname "$0")/cluster_lib.bash" "$1"
make_model torus torus
start_server --model "$WORK/torus.k10" --tile 32
for i in 1 2 3; do start_client $i --model "$WORK/torus.k10"; done
wait_for_clients 3
headless "$WORK/out" --frames 8 --size 256x256
[ "$(json_get "$WORK/out/frames.json" 'len(d["frames"])')" = 8 ] || fail "expected 8 frames"
[ "$(json_get "$WORK/out/frames.json" 'max(f["clients"] for f in d["frames"])')" = 3 ] \
    || fail "not all three clients rendered tiles"
check_identical "$WORK/torus.k10" "$WORK/out"
