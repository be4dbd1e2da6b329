#!/usr/bin/env bash
# Progressive antialiasing and the look through the cluster: server + 2 clients + headless
# display asking for 4 sample passes of each still view, with a colour, a gradient background and
# a light direction. The display sums the passes the server sends one after the other; every
# frame written must equal k10-render --samples 4 with the same look, byte for byte. Each view is
# first asked from a decoy camera that is replaced during its second pass: the change must cancel
# the decoy's passes without any of its tiles reaching the new view's sums. Then --colour-by
# level-error through the cluster, and its refusal for a model without a reference field.
source "$(dirname "$0")/cluster_lib.bash" "$1"
make_model torus torus
start_server --model "$WORK/torus.k10" --tile 32
for i in 1 2; do start_client $i --model "$WORK/torus.k10"; done
wait_for_clients 2
look=(--colour gold --background sky:navy --light 40,30)
headless "$WORK/out" --frames 2 --size 192x192 --samples 4 "${look[@]}" --supersede-after 2
[ "$(json_get "$WORK/out/frames.json" 'len(d["frames"])')" = 2 ] || fail "expected 2 frames"
[ "$(json_get "$WORK/out/frames.json" 'sorted(set(f["samples"] for f in d["frames"]))')" = "[4]" ] \
    || fail "frames.json does not record 4 sample passes per frame"
[ "$(json_get "$WORK/out/frames.json" 'd["stale_tiles_after_start"]')" = 0 ] \
    || fail "tiles of a superseded frame arrived after its successor started"
[ "$(json_get "$WORK/out/frames.json" 'd["superseded_frames"]')" -ge 1 ] \
    || fail "no decoy was superseded during its passes"
check_identical "$WORK/torus.k10" "$WORK/out" "${look[@]}"
# Without the look, the same frames differ from the look's: the options did travel.
"$BIN/k10-render" "$WORK/torus.k10" --size 128x128 --samples 4 --out "$WORK/plain.png" \
    > "$LOGS/render-plain.log" 2>&1 || fail "k10-render failed"
"$BIN/k10-render" "$WORK/torus.k10" --size 128x128 --samples 4 "${look[@]}" \
    --out "$WORK/look.png" > "$LOGS/render-look.log" 2>&1 || fail "k10-render failed"
ae=$(compare -metric AE "$WORK/plain.png" "$WORK/look.png" null: 2>&1)
[ "$ae" != 0 ] || fail "the look options change nothing in k10-render"
# One pass against four: the antialiased frame is not the pixel-centre one.
"$BIN/k10-render" "$WORK/torus.k10" --size 128x128 --samples 1 "${look[@]}" \
    --out "$WORK/one.png" > "$LOGS/render-one.log" 2>&1 || fail "k10-render failed"
ae=$(compare -metric AE "$WORK/one.png" "$WORK/look.png" null: 2>&1)
[ "$ae" != 0 ] || fail "4 samples give the 1-sample image"
# --colour-by level-error through the cluster: the clients tint each point by the model's
# reference distance field, as k10-render does.
headless "$WORK/err" --frames 1 --size 128x128 --level 2 --samples 2 --colour-by level-error
check_identical "$WORK/torus.k10" "$WORK/err" --colour-by level-error
"$BIN/k10-render" "$WORK/torus.k10" --size 128x128 --level 2 --out "$WORK/noerr.png" \
    > "$LOGS/render-noerr.log" 2>&1 || fail "k10-render failed"
ae=$(compare -metric AE "$WORK/noerr.png" "$WORK/err/frame_0000.png" null: 2>&1)
[ "$ae" != 0 ] || fail "--colour-by level-error changed nothing"
# A model without a reference field: the server refuses such a frame, the display says why in
# one line and exits 2.
[ -x "$BIN/k10-make-test-model" ] || fail "$BIN/k10-make-test-model is not built"
"$BIN/k10-make-test-model" --shape ring --balls 16 -o "$WORK/ring.k10" > "$LOGS/ring.log" 2>&1 \
    || fail "k10-make-test-model failed"
start server2 "$BIN/k10-image-server" --clients "ipc://$WORK/clients2.sock" \
    --display "ipc://$WORK/display2.sock" --model "$WORK/ring.k10"
timeout 60 "$BIN/k10-display" --server "ipc://$WORK/display2.sock" --headless --out "$WORK/bad2" \
    --colour-by level-error > "$LOGS/noref.log" 2>&1
rc=$?
[ "$rc" = 2 ] || fail "level-error on a model without a reference: exit $rc, expected 2"
grep -q "no reference distance field" "$LOGS/noref.log" || fail "the refusal does not say why"
[ "$(grep -c . "$LOGS/noref.log")" = 1 ] || fail "the refusal is not one line"
# Bad input: one clear line, exit 2.
for bad in "--samples 0" "--samples 257" "--colour nosuchcolour" "--light up"; do
    # shellcheck disable=SC2086
    "$BIN/k10-display" --server "$DISPLAY_EP" --headless --out "$WORK/bad" $bad \
        > "$LOGS/bad.log" 2>&1
    rc=$?
    [ "$rc" = 2 ] || fail "k10-display $bad: exit $rc, expected 2"
    [ "$(wc -l < "$LOGS/bad.log")" -le 2 ] || fail "k10-display $bad: more than one line"
done
note "4 passes of 2 views (each after a superseded decoy) identical to k10-render --samples 4"
