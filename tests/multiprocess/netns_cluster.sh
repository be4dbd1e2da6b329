#!/usr/bin/env bash
# A cluster across four "hosts" (network namespaces on a bridge, 1 Gbit/s tbf links, addresses
# in 192.0.2.0/24): the server on one, two clients on two others (fetching the model, no
# --model), the display on a fourth, all over tcp with --insecure. Frames are identical to
# k10-render; then a client's link is taken down mid-frame, its tiles are re-queued and every
# frame still completes, identical.
source "$(dirname "$0")/cluster_lib.bash" "$1"
source "$(dirname "$0")/netns_lib.bash"
netns_require
make_model torus torus 64
netns_bridge
netns_host server 10
netns_host client1 11
netns_host client2 12
netns_host display 13
srv=$(netns_ip server)
start server $(on_host server) "$BIN/k10-image-server" --clients "tcp://$srv:5599" \
    --display "tcp://$srv:5600" --model "$WORK/torus.k10" --insecure --tile 32
wait_for_log server 'serving clients' 10
[ "$(grep -c 'neither encrypted nor authenticated' "$LOGS/server.log")" = 1 ] \
    || fail "the server did not print exactly one --insecure warning"
for i in 1 2; do
    start "client$i" $(on_host "client$i") "$BIN/k10-raytracer" --server "tcp://$srv:5599" \
        --insecure --in-flight 3
done
wait_for_clients 2

in_host display timeout 120 "$BIN/k10-display" --server "tcp://$srv:5600" --insecure \
    --headless --out "$WORK/out1" --frames 4 --size 256x256 > "$LOGS/display.log" 2>&1 \
    || fail "k10-display across the namespaces failed"
[ "$(json_get "$WORK/out1/frames.json" 'max(f["clients"] for f in d["frames"])')" = 2 ] \
    || fail "not both clients rendered"
check_identical "$WORK/torus.k10" "$WORK/out1"

# The cable of client 2 is pulled while frames are in flight (frames follow each other back to
# back and each client holds up to 3 tiles, so it holds some when its link goes; 24 frames, as
# the framed default view renders 6 in about 0.2 s, before the link could go).
start display2 $(on_host display) timeout 120 "$BIN/k10-display" --server "tcp://$srv:5600" \
    --insecure --headless --out "$WORK/out2" --frames 24 --size 384x384
display=$LAST_PID
wait_for_file "$WORK/out2/frame_0000.png" 30
netns_link client2 down
note "client 2's link is down"
wait "$display" || fail "the display failed after client 2's link went down"
wait_for_log server 'left (missed heartbeats' 10
[ "$(json_get "$WORK/out2/frames.json" 'len(d["frames"])')" = 24 ] || fail "frames lost"
requeued=$(json_get "$WORK/out2/frames.json" 'sum(f["requeued_tiles"] for f in d["frames"])')
note "tiles re-queued after the link went down: $requeued"
[ "$requeued" -ge 1 ] || fail "no tile was re-queued: the link went down between frames?"
check_identical "$WORK/torus.k10" "$WORK/out2"
