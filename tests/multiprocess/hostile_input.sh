#!/usr/bin/env bash
# Garbage, truncated, oversized (application and ZeroMQ limits), wrong-version, multipart and
# out-of-range messages on both server ports, and raw bytes on a TCP port: every one is logged or
# dropped, the server keeps serving, and the next frames still render correctly.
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
