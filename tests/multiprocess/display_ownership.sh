#!/usr/bin/env bash
# One display owns the frame stream. While the real display renders its orbit, a second peer on
# the display port sends a rejected frame request and then a Bye, and another keeps asking for
# frames of its own: none of it may touch the real display's frames (a rejected request once made
# its sender the display, and that sender's Bye then abandoned the real frame).
source "$(dirname "$0")/cluster_lib.bash" "$1"
[ -x "$BIN/k10-net-probe" ] || fail "$BIN/k10-net-probe is not built"
make_model torus torus
start_server --model "$WORK/torus.k10" --tile 32
start_client 1 --model "$WORK/torus.k10"
wait_for_clients 1
timeout 120 "$BIN/k10-display" --server "$DISPLAY_EP" --headless --out "$WORK/out" --frames 120 \
    --size 512x512 --frame-timeout 10 > "$LOGS/display.log" 2>&1 &
DISPLAY_PID=$!
PIDS+=($DISPLAY_PID)
wait_for_log server "display .* connected" 10
"$BIN/k10-net-probe" "$DISPLAY_EP" bad-frame-request bye > "$LOGS/probe-rejected.log" 2>&1 \
    || fail "probe failed"
"$BIN/k10-net-probe" "$DISPLAY_EP" --for 1.5 display > "$LOGS/probe-second.log" 2>&1 \
    || fail "probe failed"
owner_alive=0
kill -0 "$DISPLAY_PID" 2> /dev/null && owner_alive=1
cat "$LOGS/probe-rejected.log" "$LOGS/probe-second.log"
wait "$DISPLAY_PID" || fail "the real display failed (rc $?)"
[ "$owner_alive" = 1 ] || fail "the real display ended before the second one was done: make it longer"
grep -q "^bad-frame-request frame-rejected" "$LOGS/probe-rejected.log" \
    || fail "the bad request was not rejected"
grep -q "^display .* rejected=[1-9]" "$LOGS/probe-second.log" || fail "the second display was not refused"
grep -q "^display .* started=0 tiles=0 " "$LOGS/probe-second.log" \
    || fail "the second display was given frames or tiles"
grep -q "^display .* reason=another display owns the frame stream" "$LOGS/probe-second.log" \
    || fail "the second display was not told why it was refused"
check_identical "$WORK/torus.k10" "$WORK/out"
