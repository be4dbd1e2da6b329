#!/usr/bin/env bash
# server_restart.sh over TCP (tcp://127.0.0.1, a free port): clients outlive the server and log
# their bounded back-off while it is away. After a kill -9 of the image server they come back to
# the new one on the same port
# (ZeroMQ reconnects the socket; the new server answers their first heartbeat with "unknown
# client", and they start over with a fresh hello after a back-off; a server that stays away is
# noticed after three missed heartbeats), and the next frames are still identical to k10-render.
source "$(dirname "$0")/cluster_lib.bash" "$1"
PORT=$("$PY" -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])') \
    || fail "no free tcp port on 127.0.0.1"
CLIENTS_EP=tcp://127.0.0.1:$PORT
make_model torus torus
start_server --model "$WORK/torus.k10"
for i in 1 2; do start_client $i --model "$WORK/torus.k10"; done
wait_for_clients 2
headless "$WORK/out1" --frames 2 --size 128x128
kill -9 "$SERVER_PID"
note "image server killed"
mv "$LOGS/server.log" "$LOGS/server-first.log"
start_server --model "$WORK/torus.k10"
for ((i = 0; i < 500; i++)); do
    [ "$(grep -c "joined" "$LOGS/server.log")" -ge 2 ] && break
    sleep 0.02
done
[ "$(grep -c "joined" "$LOGS/server.log")" -ge 2 ] || fail "the clients did not come back"
note "both clients reconnected over tcp"
grep -q "reconnecting in" "$LOGS/client1.log" || fail "the client did not log its back-off"
headless "$WORK/out2" --frames 3 --size 128x128
[ "$(json_get "$WORK/out2/frames.json" 'max(f["clients"] for f in d["frames"])')" = 2 ] \
    || fail "not both clients rendered after the restart"
check_identical "$WORK/torus.k10" "$WORK/out2"
