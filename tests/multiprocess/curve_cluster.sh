#!/usr/bin/env bash
# CURVE beyond loopback: the server binds tcp://*:PORT (every interface: beyond this machine, so
# it needs keys or --insecure; the peers here connect over 127.0.0.1), a listed client and
# display render frames identical to k10-render,
# and the ZAP handler keeps everyone else out: an unknown key gets no welcome, no job, no frame
# and no model; a listed client key cannot act as a display; a peer without CURVE gets nothing.
source "$(dirname "$0")/cluster_lib.bash" "$1"
[ -x "$BIN/k10-net-probe" ] || fail "$BIN/k10-net-probe is not built"
[ -x "$BIN/k10-keygen" ] || fail "$BIN/k10-keygen is not built"
make_model torus torus
K=$WORK/keys
mkdir -p "$K/clients" "$K/displays"
for who in server clients/c1 displays/d1 stranger; do
    "$BIN/k10-keygen" "$K/$who" > /dev/null || fail "k10-keygen $who failed"
done
[ "$(stat -c %a "$K/server.key")" = 600 ] || fail "secret key file is not mode 0600"
p1=$(free_tcp_port)
p2=$(free_tcp_port)
CLIENTS_BIND="tcp://*:$p1"
DISPLAY_BIND="tcp://*:$p2"
CLIENTS_EP=tcp://127.0.0.1:$p1
DISPLAY_EP=tcp://127.0.0.1:$p2
# Without keys (and without --insecure) such an endpoint is refused, with exit 2 and one line.
timeout 20 "$BIN/k10-image-server" --clients "$CLIENTS_BIND" --display "$DISPLAY_BIND" \
    > "$LOGS/nokeys.log" 2>&1
rc=$?
[ "$rc" = 2 ] || fail "a non-local endpoint without keys exited $rc, not 2"
[ "$(wc -l < "$LOGS/nokeys.log")" = 1 ] && grep -q "reaches beyond this machine: give CURVE keys" \
    "$LOGS/nokeys.log" || fail "no clear line for a non-local endpoint: $(cat "$LOGS/nokeys.log")"
# A secret key others can read is refused too.
cp "$K/server.key" "$K/loose.key" && chmod 644 "$K/loose.key"
timeout 20 "$BIN/k10-image-server" --clients "$CLIENTS_BIND" --display "$DISPLAY_BIND" \
    --key "$K/loose.key" --client-keys "$K/clients" --display-keys "$K/displays" \
    > "$LOGS/loose.log" 2>&1
rc=$?
[ "$rc" = 2 ] || fail "a readable secret key file exited $rc, not 2"

start server "$BIN/k10-image-server" --clients "$CLIENTS_BIND" --display "$DISPLAY_BIND" --key "$K/server.key" --client-keys "$K/clients" --display-keys "$K/displays" \
    --model "$WORK/torus.k10"
SERVER_PID=$LAST_PID
wait_for_log server "serving clients" 10
! grep -q "neither encrypted" "$LOGS/server.log" || fail "a keyed server warned about plain traffic"
start_client 1 --key "$K/clients/c1.key" --server-key "$K/server.pub"
wait_for_log server "client .* ready" 15
hash=$(grep -o "hash [0-9a-f]*" "$LOGS/server.log" | head -1 | cut -d' ' -f2)
[ "${#hash}" = 64 ] || fail "model hash '$hash' is not a 64-digit BLAKE2b"
timeout 120 "$BIN/k10-display" --server "$DISPLAY_EP" --key "$K/displays/d1.key" \
    --server-key "$K/server.pub" --headless --out "$WORK/out" --frames 3 --size 128x128 \
    > "$LOGS/display.log" 2>&1 || fail "the listed display failed (rc $?)"
check_identical "$WORK/torus.k10" "$WORK/out"

probe() { # NAME ENDPOINT ARGS...: runs the probe, keeps its output in $LOGS/NAME.log
    local name=$1
    shift
    "$BIN/k10-net-probe" "$@" > "$LOGS/$name.log" 2>&1 || fail "probe $name failed"
    cat "$LOGS/$name.log"
}
S="--server-key $K/server.pub"
probe stranger-client "$CLIENTS_EP" --key "$K/stranger.key" $S --hash "$hash" hello-fetch model-request
probe stranger-lasting "$CLIENTS_EP" --key "$K/stranger.key" $S --hash "$hash" --for 1.5 hoarder
probe stranger-display "$DISPLAY_EP" --key "$K/stranger.key" $S display-hello frame-request
probe client-as-display "$DISPLAY_EP" --key "$K/clients/c1.key" $S display-hello frame-request
probe plain-client "$CLIENTS_EP" --hash "$hash" hello model-request
probe plain-display "$DISPLAY_EP" display-hello frame-request
for f in stranger-client stranger-display client-as-display plain-client plain-display; do
    n=$(grep -vc " no-reply$" "$LOGS/$f.log")
    [ "$n" = 0 ] || fail "$f got an answer: $(grep -v ' no-reply$' "$LOGS/$f.log" | head -1)"
done
grep -q "^hoarder welcomes=0 jobs=0 answered=0 started=0 tiles=0 " "$LOGS/stranger-lasting.log" \
    || fail "the stranger was welcomed or given jobs"
# Positive control: the same probe with the listed client key is answered, model included.
probe listed-client "$CLIENTS_EP" --key "$K/clients/c1.key" $S --hash "$hash" hello-fetch model-request
grep -q "^hello-fetch welcome accepted=1" "$LOGS/listed-client.log" || fail "the listed key was not welcomed"
grep -q "^model-request model-chunk [1-9]" "$LOGS/listed-client.log" || fail "the listed key got no model"
grep -q "refused a CURVE connection" "$LOGS/server.log" || fail "the server did not log the refusals"
# A real client or display with an unlisted key says so and exits 2 instead of retrying silently.
timeout 20 "$BIN/k10-raytracer" --server "$CLIENTS_EP" --key "$K/stranger.key" --server-key "$K/server.pub" \
    > "$LOGS/stranger-raytracer.log" 2>&1
rc=$?
[ "$rc" = 2 ] || fail "a raytracer with an unlisted key exited $rc, not 2"
grep -q "server refused this key" "$LOGS/stranger-raytracer.log" || fail "no clear line for the refused key"
timeout 20 "$BIN/k10-display" --server "$DISPLAY_EP" --key "$K/clients/c1.key" --server-key "$K/server.pub" \
    --headless --out "$WORK/refused" --frames 1 > "$LOGS/refused-display.log" 2>&1
rc=$?
[ "$rc" = 2 ] || fail "a display with a client key exited $rc, not 2"
grep -q "server refused this key" "$LOGS/refused-display.log" || fail "no clear line for the refused display key"
kill -0 "$SERVER_PID" || fail "the server died"
note "unknown keys, a client key on the display port and plain peers got no answer"
