#!/usr/bin/env bash
# kill -9 of a client while frames are in flight: every frame still completes (its tiles are
# re-queued once its heartbeats stop) and is still identical to k10-render.
source "$(dirname "$0")/cluster_lib.bash" "$1"
make_model torus torus
start_server --model "$WORK/torus.k10" --tile 32
for i in 1 2 3; do start_client $i --model "$WORK/torus.k10" --in-flight 3; done
victim=$LAST_PID
# The victim must have joined before frames start, or it may never hold a tile.
wait_for_clients 3
timeout 120 "$BIN/k10-display" --server "$DISPLAY_EP" --headless --out "$WORK/out" --frames 12 \
    --size 256x256 > "$LOGS/display.log" 2>&1 &
display=$!
PIDS+=($display)
wait_for_file "$WORK/out/frame_0001.png" 30
kill -9 "$victim"
note "killed client 3 (pid $victim) after frame 1"
wait "$display" || fail "the display failed after the client was killed"
# The server notices the dead client by its missed heartbeats, or sooner when a send to it fails.
wait_for_log server 'left (missed heartbeats\|left (unreachable' 10
[ "$(json_get "$WORK/out/frames.json" 'len(d["frames"])')" = 12 ] || fail "frames lost"
requeued=$(json_get "$WORK/out/frames.json" 'sum(f["requeued_tiles"] for f in d["frames"])')
note "tiles re-queued after the kill: $requeued"
# Whether it held a tile at the moment of the kill is timing; re-queueing itself is covered by
# the server unit tests (dead clients), so here it is reported, not required.
[ "$requeued" -ge 1 ] || note "the killed client held no tile when it died"
check_identical "$WORK/torus.k10" "$WORK/out"
