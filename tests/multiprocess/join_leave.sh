#!/usr/bin/env bash
# A client that joins mid-run receives tiles; one that leaves (SIGTERM: it says bye) causes no
# lost frame, and every frame stays identical to k10-render.
source "$(dirname "$0")/cluster_lib.bash" "$1"
make_model torus torus
start_server --model "$WORK/torus.k10" --tile 32
start_client 1 --model "$WORK/torus.k10"
first=$LAST_PID
# 512x512 so the 30 frames outlast a client's start-up (at 256x256 they took well under 1 s).
timeout 120 "$BIN/k10-display" --server "$DISPLAY_EP" --headless --out "$WORK/out" --frames 30 \
    --size 512x512 > "$LOGS/display.log" 2>&1 &
display=$!
PIDS+=($display)
wait_for_file "$WORK/out/frame_0002.png" 30
start_client 2 --model "$WORK/torus.k10"
note "client 2 joined after frame 2"
wait_for_log server "client .* joined" 5
wait_for_file "$WORK/out/frame_0012.png" 60
kill -TERM "$first"
note "client 1 left after frame 12"
wait "$display" || fail "the display failed"
[ "$(json_get "$WORK/out/frames.json" 'len(d["frames"])')" = 30 ] || fail "frames lost"
[ "$(json_get "$WORK/out/frames.json" 'max(f["clients"] for f in d["frames"])')" = 2 ] \
    || fail "the joining client never rendered a tile of a frame"
grep -q "said bye" "$LOGS/server.log" || fail "the leaving client was not seen leaving"
check_identical "$WORK/torus.k10" "$WORK/out"
