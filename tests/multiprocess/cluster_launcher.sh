#!/usr/bin/env bash
# deploy/k10-cluster: without $DISPLAY it runs headless, writes the orbit and every log in one
# folder, and leaves no process behind when the display exits; on SIGINT (Ctrl-C) it stops
# everything it started.
source "$(dirname "$0")/cluster_lib.bash" "$1"
launcher=$(cd "$(dirname "$0")/../.." && pwd)/deploy/k10-cluster
make_model torus torus
unset DISPLAY
K10_BIN=$BIN timeout 60 "$launcher" "$WORK/torus.k10" --clients 2 --size 128x128 --frames 3 \
    --logs "$WORK/run1" > "$LOGS/launcher1.log" 2>&1 || fail "k10-cluster failed"
for f in server client1 client2 display; do [ -s "$WORK/run1/$f.log" ] || fail "no $f.log"; done
[ -f "$WORK/run1/frames/frame_0002.png" ] || fail "the headless orbit was not written"
check_identical "$WORK/torus.k10" "$WORK/run1/frames"
for p in $(cat "$WORK/run1/pids"); do kill -0 "$p" 2>/dev/null && fail "process $p survived"; done

# --curve: the launcher makes a key pair per process and every connection is authenticated.
K10_BIN=$BIN timeout 60 "$launcher" "$WORK/torus.k10" --clients 2 --size 128x128 --frames 2 \
    --curve --logs "$WORK/run-curve" > "$LOGS/launcher-curve.log" 2>&1 || fail "k10-cluster --curve failed"
grep -q "CURVE on: 2 client keys, 1 display keys" "$WORK/run-curve/server.log" \
    || fail "the --curve server did not run with the launcher's keys"
[ "$(grep -c ' joined ' "$WORK/run-curve/server.log")" -ge 1 ] || fail "no client joined under CURVE"
check_identical "$WORK/torus.k10" "$WORK/run-curve/frames"

# Ctrl-C in the middle of a long orbit. Background jobs of a script start with SIGINT ignored
# (and bash cannot trap a signal ignored at entry), so restore the default before exec, as a
# terminal's foreground job would have it.
K10_BIN=$BIN "$PY" -c 'import os, signal, sys
signal.signal(signal.SIGINT, signal.SIG_DFL)
os.execvp(sys.argv[1], sys.argv[1:])' "$launcher" "$WORK/torus.k10" --clients 2 --size 256x256 --frames 100000 \
    --logs "$WORK/run2" > "$LOGS/launcher2.log" 2>&1 &
launcher_pid=$!
PIDS+=($launcher_pid)
wait_for_file "$WORK/run2/frames/frame_0001.png" 30
kill -INT "$launcher_pid"
for ((i = 0; i < 150; i++)); do kill -0 "$launcher_pid" 2>/dev/null || break; sleep 0.02; done
kill -0 "$launcher_pid" 2>/dev/null && fail "the launcher ignored SIGINT"
for p in $(cat "$WORK/run2/pids"); do kill -0 "$p" 2>/dev/null && fail "process $p survived Ctrl-C"; done
grep -q "said bye" "$WORK/run2/server.log" || fail "clients did not leave cleanly"
note "launcher ran headless, kept its logs together and cleaned up on exit and on Ctrl-C"
