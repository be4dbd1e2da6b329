#!/usr/bin/env bash
# Traffic is not readable on the wire: a client fetches the model from the server once in the
# clear (loopback, no keys) and once with CURVE; a capture of the test's port on the loopback
# holds the model's plaintext source name the first time and not the second. Skipped (77) where
# tcpdump cannot capture (not installed, or no permission).
source "$(dirname "$0")/cluster_lib.bash" "$1"
[ -x "$BIN/k10-keygen" ] || fail "$BIN/k10-keygen is not built"
command -v tcpdump > /dev/null || { note "tcpdump is not installed: skipped"; exit 77; }
make_model torus torus
MARKER="synth:torus" # the model's source, inside the model file the client fetches
K=$WORK/keys
mkdir -p "$K"
for who in server client display; do "$BIN/k10-keygen" "$K/$who" > /dev/null || fail "keygen"; done
free_port() { "$PY" -c "import socket; s=socket.socket(); s.bind(('$1',0)); print(s.getsockname()[1])"; }

# capture_fetch NAME HOST SERVER-ARGS -- CLIENT-ARGS: one model fetch under tcpdump; sets COUNT
# to how many times the marker appears in the capture. (Not run in a subshell, so that every
# process it starts is in PIDS for the clean-up.)
capture_fetch() {
    local name=$1 host=$2 port
    shift 2
    local server_args=() client_args=()
    while [ "$1" != "--" ]; do server_args+=("$1"); shift; done
    shift
    client_args=("$@")
    port=$(free_port "$host")
    tcpdump -i lo -U -n --immediate-mode -w "$WORK/$name.pcap" "tcp port $port" > "$LOGS/tcpdump-$name.log" 2>&1 &
    local dump=$!
    PIDS+=($dump)
    local i
    for ((i = 0; i < 250; i++)); do
        grep -q "listening on" "$LOGS/tcpdump-$name.log" && break
        kill -0 "$dump" 2> /dev/null || break
        sleep 0.02
    done
    if ! grep -q "listening on" "$LOGS/tcpdump-$name.log"; then
        note "tcpdump cannot capture here ($(head -1 "$LOGS/tcpdump-$name.log")): skipped"
        exit 77
    fi
    start "server-$name" "$BIN/k10-image-server" --clients "tcp://$host:$port" \
        --display "ipc://$WORK/display-$name.sock" --model "$WORK/torus.k10" "${server_args[@]}"
    local server=$LAST_PID
    start "client-$name" "$BIN/k10-raytracer" --server "tcp://$host:$port" "${client_args[@]}"
    local client=$LAST_PID
    wait_for_log "server-$name" "client .* ready" 20
    kill -TERM "$client" "$server" 2> /dev/null
    wait "$client" "$server" 2> /dev/null
    sleep 0.5 # let the capture take in the last packets
    kill -INT "$dump" 2> /dev/null
    wait "$dump" 2> /dev/null
    [ -s "$WORK/$name.pcap" ] || fail "the $name capture is empty"
    COUNT=$(grep -a -c -- "$MARKER" "$WORK/$name.pcap")
}

capture_fetch plain 127.0.0.1 --
plain=$COUNT
[ "$plain" -ge 1 ] || fail "the marker is not in the plain capture: the check would prove nothing"
printf '%s\n' "$("$BIN/k10-keygen" --print-public "$K/client")" > "$K/clients.txt"
printf '%s\n' "$("$BIN/k10-keygen" --print-public "$K/display")" > "$K/displays.txt"
capture_fetch curve 127.0.0.2 --key "$K/server.key" --client-keys "$K/clients.txt" \
    --display-keys "$K/displays.txt" -- --key "$K/client.key" --server-key "$K/server.pub"
secure=$COUNT
[ "$secure" = 0 ] || fail "the model's plaintext is readable in the CURVE capture ($secure times)"
note "marker '$MARKER': $plain times in the plain capture, 0 with CURVE ($(stat -c %s "$WORK/curve.pcap") bytes captured)"
