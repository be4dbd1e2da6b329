#!/usr/bin/env bash
# A camera change mid-frame: the display asks for a decoy view, then replaces it after 4 tiles.
# No tile of the old frame may reach the display after the new one starts, the server drops the
# late tiles, and the frames that complete are identical to k10-render.
source "$(dirname "$0")/cluster_lib.bash" "$1"
make_model torus torus
start_server --model "$WORK/torus.k10" --tile 32
for i in 1 2; do start_client $i --model "$WORK/torus.k10" --in-flight 3; done
headless "$WORK/out" --frames 6 --size 256x256 --supersede-after 4
stale=$(json_get "$WORK/out/frames.json" 'd["stale_tiles_after_start"]')
superseded=$(json_get "$WORK/out/frames.json" 'd["superseded_frames"]')
dropped=$(json_get "$WORK/out/frames.json" 'd["server_dropped_tiles"]')
note "superseded frames $superseded, late tiles dropped by the server $dropped, stale tiles seen $stale"
[ "$stale" = 0 ] || fail "$stale tiles of an old frame reached the display after the new one started"
[ "$superseded" -ge 1 ] || fail "no frame was superseded mid-way"
[ "$dropped" -ge 1 ] || fail "the server dropped no late tile"
check_identical "$WORK/torus.k10" "$WORK/out"
