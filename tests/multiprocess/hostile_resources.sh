#!/usr/bin/env bash
# Peers that ask and never read, and floods of bad messages: the server's memory stays flat (a
# model hoarder grew it from 8.5 to 575 MB), its reject log is rate-limited with counters (one
# probe wrote 1.1 MB of log), and it keeps serving correct frames.
source "$(dirname "$0")/cluster_lib.bash" "$1"
[ -x "$BIN/k10-net-probe" ] || fail "$BIN/k10-net-probe is not built"
make_model torus torus 96
start_server --model "$WORK/torus.k10" --tile 32
start_client 1 --model "$WORK/torus.k10"
wait_for_log server "client .* joined" 10
hash=$(grep -o "hash [0-9a-f]*" "$LOGS/server.log" | head -1 | cut -d' ' -f2)
rss_kb() { awk '/^VmRSS/ {print $2}' "/proc/$SERVER_PID/status"; }
model_kb=$(( $(stat -c %s "$WORK/torus.k10") / 1024 ))
before=$(rss_kb)
# 3000 requests for the model, never read: served once, the rest refused.
"$BIN/k10-net-probe" "$CLIENTS_EP" --hash "$hash" hoard 3000 > "$LOGS/hoard.log" 2>&1 &
hoarder=$!
PIDS+=($hoarder)
sleep 3 # the hoarder holds its connection open (5 s) without reading
during=$(rss_kb)
kill -0 "$hoarder" 2>/dev/null || fail "the hoarder ended early: $(cat "$LOGS/hoard.log")"
growth=$(( during - before ))
note "server RSS ${before} kB -> ${during} kB with a hoarder (model ${model_kb} kB x 3000 requests)"
[ "$growth" -lt $(( 4 * model_kb + 8192 )) ] || fail "the hoarder grew the server by ${growth} kB"
wait "$hoarder"
# 20000 garbage messages: the log holds a bounded number of reject lines and the counters.
log_before=$(stat -c %s "$LOGS/server.log")
"$BIN/k10-net-probe" "$CLIENTS_EP" flood 20000 > "$LOGS/flood.log" 2>&1 || fail "flood probe failed"
sleep 1.5
"$BIN/k10-net-probe" "$CLIENTS_EP" garbage >> "$LOGS/flood.log" 2>&1 # after the limiter's second
log_growth=$(( $(stat -c %s "$LOGS/server.log") - log_before ))
lines=$(grep -c "rejected message from" "$LOGS/server.log")
note "flood of 20000: ${lines} reject lines in the log, ${log_growth} bytes of log"
[ "$log_growth" -lt 100000 ] || fail "the flood wrote ${log_growth} bytes of log"
grep -q "more rejections not logged" "$LOGS/server.log" || fail "no rate-limit counts in the log"
kill -0 "$SERVER_PID" || fail "the server died"
headless "$WORK/out" --frames 2 --size 128x128
check_identical "$WORK/torus.k10" "$WORK/out"
