#!/usr/bin/env bash
# No shared file system: a client without --model fetches the model from the server once and
# keeps it under $XDG_CACHE_HOME/k10/ (default ~/.cache/k10/) by hash; a restarted client loads
# it from there (verified) without fetching; a corrupt cache file is detected, removed and
# fetched again. HOME and XDG_CACHE_HOME point into the test's own folder.
source "$(dirname "$0")/cluster_lib.bash" "$1"
make_model torus torus
export HOME=$WORK/home XDG_CACHE_HOME=$WORK/xdg
mkdir -p "$HOME"
CACHE=$XDG_CACHE_HOME/k10
start_server --model "$WORK/torus.k10" --tile 32

start_client 1
wait_for_log client1 "model fetched and verified" 20
cached=("$CACHE"/*.k10)
[ "${#cached[@]}" = 1 ] && [ -f "${cached[0]}" ] || fail "no model file in $CACHE after the fetch"
ls "$CACHE" | grep -q part && fail "a temporary fetch file was left in $CACHE"
cmp -s "${cached[0]}" "$WORK/torus.k10" || fail "the cached model differs from the server's file"
note "fetched into $(basename "${cached[0]}")"
kill -TERM "$LAST_PID"; wait "$LAST_PID" 2>/dev/null

# A restart: loaded from the cache, no fetch.
start_client 2
wait_for_log client2 "cached at" 20
grep -q "fetching model" "$LOGS/client2.log" && fail "the restarted client fetched the model again"
headless "$WORK/out" --frames 2 --size 128x128
[ "$(json_get "$WORK/out/frames.json" 'min(f["clients"] for f in d["frames"])')" = 1 ] \
    || fail "the client that used its cache did not render"
check_identical "$WORK/torus.k10" "$WORK/out"
kill -TERM "$LAST_PID"; wait "$LAST_PID" 2>/dev/null

# Corrupt the cached file in its middle: detected, removed, fetched again.
size=$(stat -c %s "${cached[0]}")
printf 'corrupted by the test' | dd of="${cached[0]}" bs=1 seek=$((size / 2)) conv=notrunc status=none
start_client 3
wait_for_log client3 "model fetched and verified" 20
grep -q "corrupt" "$LOGS/client3.log" || fail "the corrupt cache file was not reported"
cmp -s "${cached[0]}" "$WORK/torus.k10" || fail "the cache was not repaired by the new fetch"
note "corrupt cache: $(grep corrupt "$LOGS/client3.log" | head -1 | sed 's/.*\] //')"
kill -TERM "$LAST_PID"; wait "$LAST_PID" 2>/dev/null

# The server comes back with another model: a client whose model came from a server follows it.
start_client 5
C5=$LAST_PID
wait_for_log client5 "cached at" 20
kill -9 "$SERVER_PID"
mv "$LOGS/server.log" "$LOGS/server-torus.log"
make_model sphere sphere 24
start_server --model "$WORK/sphere.k10" --tile 32
wait_for_log client5 "now renders model" 20
wait_for_log client5 "model fetched and verified" 20
headless "$WORK/out-sphere" --frames 2 --size 128x128
check_identical "$WORK/sphere.k10" "$WORK/out-sphere"
[ "$(ls "$CACHE"/*.k10 | wc -l)" = 2 ] || fail "both models should now be in the cache"
note "client followed the restarted server to its new model"
kill -TERM "$C5"; wait "$C5" 2>/dev/null

# Without XDG_CACHE_HOME the cache is ~/.cache/k10.
unset XDG_CACHE_HOME
start_client 4
wait_for_log client4 "model fetched and verified" 20
ls "$HOME/.cache/k10/"*.k10 > /dev/null 2>&1 || fail "no model in ~/.cache/k10 without XDG_CACHE_HOME"
note "cache without XDG_CACHE_HOME: ~/.cache/k10"
