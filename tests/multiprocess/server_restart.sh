#!/usr/bin/env bash
# Clients outlive the server: after a kill -9 of the image server they come back to the new one
# (ZeroMQ reconnects the socket; the new server answers their first heartbeat with "unknown
# client", and they start over with a fresh hello after a back-off; a server that stays away is
# noticed after three missed heartbeats), and the next frames are still identical to k10-render.
# Run over ipc, then again over tcp on 127.0.0.1 (the new server binds the same port).
source "$(dirname "$0")/cluster_lib.bash" "$1"
make_model torus torus

restart_round() {
    local tag=$1 i
    start_server --model "$WORK/torus.k10"
    for i in 1 2; do start_client "$tag-$i" --model "$WORK/torus.k10"; done
    headless "$WORK/$tag-out1" --frames 2 --size 128x128
    kill -9 "$SERVER_PID"
    note "$tag: image server killed"
    mv "$LOGS/server.log" "$LOGS/server-$tag-first.log"
    start_server --model "$WORK/torus.k10"
    for ((i = 0; i < 500; i++)); do
        [ "$(grep -c "joined" "$LOGS/server.log")" -ge 2 ] && break
        sleep 0.02
    done
    [ "$(grep -c "joined" "$LOGS/server.log")" -ge 2 ] || fail "$tag: the clients did not come back"
    note "$tag: both clients reconnected"
    headless "$WORK/$tag-out2" --frames 3 --size 128x128
    [ "$(json_get "$WORK/$tag-out2/frames.json" 'max(f["clients"] for f in d["frames"])')" = 2 ] \
        || fail "$tag: not both clients rendered after the restart"
    check_identical "$WORK/torus.k10" "$WORK/$tag-out2"
    # This round's processes end before the next round starts.
    for p in "${PIDS[@]:1}"; do kill -TERM "$p" 2> /dev/null; done
    wait "${PIDS[@]:1}" 2> /dev/null # (the watchdog, PIDS[0], keeps running)
    mv "$LOGS/server.log" "$LOGS/server-$tag-second.log"
}
restart_round ipc
use_tcp
note "over $CLIENTS_EP and $DISPLAY_EP"
restart_round tcp
