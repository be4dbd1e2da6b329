#!/usr/bin/env bash
# Compressed tiles: a client offering lz4 and one offering only rgb8 (an older peer), a display
# asking for lz4, then one asking for raw rgb8: every frame identical to k10-render either way,
# and frames.json reports the bytes on the wire (compressed well under the raw pixels).
source "$(dirname "$0")/cluster_lib.bash" "$1"
make_model torus torus
start_server --model "$WORK/torus.k10" --tile 32
start_client 1 --model "$WORK/torus.k10"
start_client 2 --model "$WORK/torus.k10" --encodings rgb8
wait_for_clients 2
for enc in lz4 rgb8; do
    headless "$WORK/out-$enc" --frames 4 --size 256x256 --encoding "$enc"
    mv "$LOGS/display.log" "$LOGS/display-$enc.log"
    [ "$(json_get "$WORK/out-$enc/frames.json" 'max(f["clients"] for f in d["frames"])')" = 2 ] \
        || fail "not both clients rendered tiles with --encoding $enc"
    [ "$(json_get "$WORK/out-$enc/frames.json" 'd["undecodable_tiles"]')" = 0 ] \
        || fail "the display refused tiles with --encoding $enc"
    check_identical "$WORK/torus.k10" "$WORK/out-$enc"
    note "$enc: $(json_get "$WORK/out-$enc/frames.json" \
        '"%d wire bytes per frame for %d pixel bytes" % (sum(f["wire_bytes"] for f in d["frames"]) / len(d["frames"]), d["frames"][0]["pixel_bytes"])')"
done
# Raw on the wire carries at least the pixels; lz4 (half the tiles come raw from client 2 and
# are forwarded raw) stays below the raw frame.
json_get "$WORK/out-rgb8/frames.json" \
    'all(f["wire_bytes"] >= f["pixel_bytes"] == 3 * 256 * 256 for f in d["frames"])' | grep -q True \
    || fail "rgb8 frames report fewer wire bytes than pixels"
lz4=$(json_get "$WORK/out-lz4/frames.json" 'sum(f["wire_bytes"] for f in d["frames"])')
raw=$(json_get "$WORK/out-rgb8/frames.json" 'sum(f["wire_bytes"] for f in d["frames"])')
[ "$lz4" -lt "$raw" ] || fail "lz4 frames took $lz4 bytes on the wire, raw $raw"
grep -q "tiles as lz4" "$LOGS/server.log" || fail "the server did not log the display's encodings"
