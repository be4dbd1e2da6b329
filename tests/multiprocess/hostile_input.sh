#!/usr/bin/env bash
# Garbage, truncated, oversized (application and ZeroMQ limits), wrong-version, multipart and
# out-of-range messages on both server ports, and raw bytes on a TCP port: every one is logged or
# dropped, the server keeps serving, and the next frames still render correctly. Then hostile
# peers during a run: a liar (answers white tiles), a hoarder (takes jobs, heartbeats, never
# answers) and a second display asking for frames of its own. The real display must get every
# frame right, and the liar (answering in LZ4, as real clients do) must be caught (by the spot
# checks) within 100 frames, and no honest client with it.
source "$(dirname "$0")/cluster_lib.bash" "$1"
[ -x "$BIN/k10-net-probe" ] || fail "$BIN/k10-net-probe is not built"
make_model torus torus
port=$("$PY" -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
CLIENTS_EP=tcp://127.0.0.1:$port
start_server --model "$WORK/torus.k10" --tile 32
start_client 1 --model "$WORK/torus.k10"
wait_for_log server "client .* joined" 10
hash=$(grep -o "hash [0-9a-f]*" "$LOGS/server.log" | head -1 | cut -d' ' -f2)
"$BIN/k10-net-probe" "$CLIENTS_EP" garbage truncated oversized wrong-version multipart huge \
    unknown-frame > "$LOGS/probe-clients.log" 2>&1 || fail "probe failed"
"$BIN/k10-net-probe" "$CLIENTS_EP" --hash "$hash" hello unknown-frame bad-tile bye \
    >> "$LOGS/probe-clients.log" 2>&1 || fail "probe failed"
"$BIN/k10-net-probe" "$DISPLAY_EP" garbage truncated oversized wrong-version multipart huge \
    bad-frame-request > "$LOGS/probe-display.log" 2>&1 || fail "probe failed"
# Not even ZMTP: raw bytes straight onto the TCP port.
(exec 3<> "/dev/tcp/127.0.0.1/$port" && head -c 4096 /dev/urandom >&3 && exec 3>&-) 2>/dev/null || true
cat "$LOGS/probe-clients.log" "$LOGS/probe-display.log"
for kind in garbage truncated oversized wrong-version multipart; do
    grep -q "^$kind reject" "$LOGS/probe-clients.log" || fail "client port: $kind not rejected"
    grep -q "^$kind reject" "$LOGS/probe-display.log" || fail "display port: $kind not rejected"
done
grep -q "^unknown-frame reject unknown client" "$LOGS/probe-clients.log" || fail "stranger's tile not rejected"
grep -q "^hello welcome accepted=1" "$LOGS/probe-clients.log" || fail "probe hello not welcomed"
grep -q "^unknown-frame reject tile result for unknown frame" "$LOGS/probe-clients.log" \
    || fail "unknown frame not rejected"
grep -q "^bad-tile reject" "$LOGS/probe-clients.log" || fail "out-of-range tile not rejected"
grep -q "^bad-frame-request frame-rejected level" "$LOGS/probe-display.log" \
    || fail "out-of-range level not rejected"
kill -0 "$SERVER_PID" || fail "the server died"
n=$(grep -c "rejected" "$LOGS/server.log")
note "server logged $n rejections and kept serving"
headless "$WORK/out" --frames 2 --size 256x256
check_identical "$WORK/torus.k10" "$WORK/out"

# ---- hostile peers during a run ----
start_client 2 --model "$WORK/torus.k10"
joined() { grep -c ' joined ' "$LOGS/server.log"; }
for ((i = 0; i < 500 && $(joined) < 3; i++)); do sleep 0.02; done
start liar "$BIN/k10-net-probe" "$CLIENTS_EP" --hash "$hash" --for 90 liar
start hoarder "$BIN/k10-net-probe" "$CLIENTS_EP" --hash "$hash" --for 90 hoarder
wait_for_log server "k10-net-probe liar.* joined" 10
wait_for_log server "k10-net-probe hoarder.* joined" 10
displays=$(grep -c "display .* connected" "$LOGS/server.log")
timeout 150 "$BIN/k10-display" --server "$DISPLAY_EP" --headless --out "$WORK/hostile" \
    --frames 150 --size 320x320 --frame-timeout 20 > "$LOGS/display-hostile.log" 2>&1 &
DISPLAY_PID=$!
PIDS+=($DISPLAY_PID)
for ((i = 0; i < 500 && $(grep -c "display .* connected" "$LOGS/server.log") <= displays; i++)); do
    sleep 0.02
done
"$BIN/k10-net-probe" "$DISPLAY_EP" --for 1.5 display > "$LOGS/second-display.log" 2>&1 \
    || fail "probe failed"
owner_alive=0
kill -0 "$DISPLAY_PID" 2> /dev/null && owner_alive=1
wait "$DISPLAY_PID" || fail "the real display failed among hostile peers (rc $?)"
[ "$owner_alive" = 1 ] || fail "the real display ended before the second one was done"
check_identical "$WORK/torus.k10" "$WORK/hostile"
grep -q "dropped as a liar" "$LOGS/server.log" || fail "the liar was not caught"
# The liar answered as a real client does today, in LZ4 (the display asks for it): copies are
# compared as pixels, so its LZ4 lies are caught and the honest clients' LZ4 tiles agree.
grep -q "^liar .* dropped=1 lz4=[1-9]" "$LOGS/liar.log" \
    || fail "the liar did not answer in LZ4 before it was dropped: $(cat "$LOGS/liar.log")"
! grep "dropped as a liar" "$LOGS/server.log" | grep -qv "k10-net-probe liar" \
    || fail "an honest client was taken for a liar"
grep "dropped as a liar" "$LOGS/server.log" | grep -q "k10-net-probe liar" \
    || fail "the wrong client was named a liar"
grep -q "k10-net-probe hoarder.* missed the deadline" "$LOGS/server.log" \
    || fail "the hoarder's jobs were never re-issued"
caught=$(json_get "$WORK/hostile/frames.json" \
    "next((i for i, f in enumerate(d['frames']) if f['liars_dropped'] >= 1), -1)")
[ "$caught" -ge 0 ] && [ "$caught" -lt 100 ] || fail "liar caught at frame $caught"
[ "$(json_get "$WORK/hostile/frames.json" "d['server_liars_dropped']")" = "1" ] \
    || fail "frames.json does not count exactly the one liar"
json_get "$WORK/hostile/frames.json" "d['server_last_liar']" | grep -q "k10-net-probe liar" \
    || fail "frames.json does not name the liar"
expired=$(json_get "$WORK/hostile/frames.json" "d['server_jobs_expired']")
slowest=$(json_get "$WORK/hostile/frames.json" "round(max(f['display_ms'] for f in d['frames']))")
grep -q "^display .* rejected=[1-9].*reason=another display owns" "$LOGS/second-display.log" \
    || fail "the second display was not refused"
note "liar caught during frame $caught of 150; $expired jobs re-issued after their deadline; slowest frame $slowest ms"
grep -q "^display .* started=0 tiles=0 " "$LOGS/second-display.log" \
    || fail "the second display was given frames or tiles"
