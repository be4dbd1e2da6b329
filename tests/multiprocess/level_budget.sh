#!/usr/bin/env bash
# The frame-budget level of detail, headless: an orbit driven with --fps chooses the level and
# size of each moving frame, ends with the full-quality frame, records it all in frames.json,
# and every frame (geomorph levels included) equals k10-render's. Bad --fps / --level: exit 2.
source "$(dirname "$0")/cluster_lib.bash" "$1"
make_model torus torus
start_server --model "$WORK/torus.k10" --tile 32
for i in 1 2; do start_client $i --model "$WORK/torus.k10"; done
wait_for_clients 2
# A budget no 2-core cluster meets at this size: the budget must lower the quality.
headless "$WORK/out" --frames 10 --size 384x384 --fps 400 --level 1
F=$WORK/out/frames.json
[ "$(json_get "$F" 'len(d["frames"])')" = 11 ] || fail "expected 10 moving frames and the still one"
[ "$(json_get "$F" 'd["frames"][-1]["file"]')" = frame_still.png ] || fail "no still frame last"
[ "$(json_get "$F" 'd["frames"][-1]["size"] == [384, 384] and d["frames"][-1]["level"] == 1')" = True ] \
    || fail "the still frame is not the full size at the user's level"
[ "$(json_get "$F" 'any(f["size"][0] < 384 or f["level"] > 1 for f in d["frames"][:-1])')" = True ] \
    || fail "an impossible budget did not lower the quality of any moving frame"
[ "$(json_get "$F" 'all(f["level"] >= 1 for f in d["frames"])')" = True ] \
    || fail "a moving frame was finer than the user's level"
note "$(json_get "$F" 'd["budget"]'); chosen (level, width): $(json_get "$F" '[(round(f["level"], 2), f["size"][0]) for f in d["frames"]]')"
[ "$(json_get "$F" 'd["budget"]["still_after_motion_ms"] > 0 and d["budget"]["fps_held"] > 0')" = True ] \
    || fail "frames.json lacks the budget figures"
check_identical "$WORK/torus.k10" "$WORK/out"
# Bad input: one line, exit 2.
for args in "--fps 0" "--fps -3" "--fps nan" "--level 99" "--level 8.5" "--level -1"; do
    timeout 20 "$BIN/k10-display" --server "$DISPLAY_EP" --headless --out "$WORK/bad" $args \
        > "$LOGS/bad.log" 2>&1
    rc=$?
    [ "$rc" = 2 ] || fail "k10-display $args exited $rc, expected 2: $(cat "$LOGS/bad.log")"
    [ "$(grep -cv '^\[' "$LOGS/bad.log")" = 1 ] || fail "k10-display $args: not one line: $(cat "$LOGS/bad.log")"
done
note "driven orbit and bad flags ok"
# A geomorph level through the cluster: the clients build level 2.5 and the frames equal
# k10-render --level 2.5.
headless "$WORK/morph" --frames 3 --size 160x160 --level 2.5
[ "$(json_get "$WORK/morph/frames.json" 'd["frames"][0]["level"]')" = 2.5 ] || fail "frames.json lacks t = 2.5"
check_identical "$WORK/torus.k10" "$WORK/morph"
