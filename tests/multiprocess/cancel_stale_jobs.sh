#!/usr/bin/env bash
# Cancel stale work: when a camera change supersedes a frame, the server tells the clients to drop
# the jobs of the old frame they have not started. The display asks for a decoy view and replaces
# it after 4 tiles, each time; the clients hold many jobs (quick tiles, 3 credits), so some of the
# decoy's jobs are dropped unrendered: counted by the server (FrameStats, frames.json) and in the
# tiles it accounts for. The frames that complete are identical to k10-render.
source "$(dirname "$0")/cluster_lib.bash" "$1"
make_model torus torus
start_server --model "$WORK/torus.k10" --tile 16 --max-in-flight 3
for i in 1 2; do start_client $i --model "$WORK/torus.k10" --in-flight 3; done
wait_for_clients 2
headless "$WORK/out" --frames 6 --size 384x384 --supersede-after 4
F=$WORK/out/frames.json
cancelled=$(json_get "$F" 'd["server_cancelled_jobs"]')
superseded=$(json_get "$F" 'd["superseded_frames"]')
dropped=$(json_get "$F" 'd["server_dropped_tiles"]')
stale=$(json_get "$F" 'd["stale_tiles_after_start"]')
note "superseded frames $superseded: jobs cancelled unrendered $cancelled, late tiles dropped $dropped, stale tiles seen $stale"
[ "$superseded" -ge 1 ] || fail "no frame was superseded mid-way"
[ "$cancelled" -ge 1 ] || fail "no job of a superseded frame was cancelled"
[ "$stale" = 0 ] || fail "$stale tiles of an old frame reached the display after the new one started"
# Every job sent came back as a tile or was dropped unrendered: the server's accounting at exit.
kill -TERM "$SERVER_PID"
wait_for_log server "stopped:" 10
line=$(grep "stopped:" "$LOGS/server.log")
note "server: ${line#*stopped: }"
echo "$line" | grep -q "$cancelled jobs of superseded frames cancelled" \
    || fail "the server's total of cancelled jobs differs from FrameStats' $cancelled"
check_identical "$WORK/torus.k10" "$WORK/out"
