#!/usr/bin/env bash
# The window's progressive antialiasing (Xvfb): with --samples 4 and a look, once the camera is
# still the title counts the passes up to 4/4 and the picture (P saves it) is exactly
# k10-render --samples 4 with the same look; a drag sends a one-pass moving frame, and the still
# image after it converges again.
source "$(dirname "$0")/cluster_lib.bash" "$1"
for tool in Xvfb xdotool import; do
    command -v $tool > /dev/null || fail "$tool is missing (deploy/setup.sh installs xvfb, xdotool, imagemagick)"
done
make_model torus torus
start_server --model "$WORK/torus.k10" --tile 32
for i in 1 2; do start_client $i --model "$WORK/torus.k10"; done
Xvfb -displayfd 3 -screen 0 640x640x24 -nolisten tcp 3> "$WORK/display-number" \
    > "$LOGS/xvfb.log" 2>&1 &
PIDS+=($!)
for ((i = 0; i < 250; i++)); do [ -s "$WORK/display-number" ] && break; sleep 0.02; done
[ -s "$WORK/display-number" ] || fail "Xvfb did not start"
export DISPLAY=:$(cat "$WORK/display-number")

look=(--colour teal --background white:slate --light headlight)
start display "$BIN/k10-display" --server "$DISPLAY_EP" --size 240x200 --out "$WORK/shots" \
    --samples 4 "${look[@]}"
display=$LAST_PID
wid=$(timeout 15 xdotool search --sync --name "^K10" | head -1)
[ -n "$wid" ] || fail "no K10 window appeared"
# wait_title TEXT: until the title contains TEXT (10 s).
wait_title() {
    local i
    for ((i = 0; i < 50; i++)); do
        title=$(xdotool getwindowname "$wid")
        [[ "$title" == *"$1"* ]] && return 0
        sleep 0.2
    done
    fail "the title never showed '$1': $title"
}
wait_title "samples 4/4"
note "still: $title"
xdotool key --window "$wid" p
wait_for_file "$WORK/shots/k10-screenshot-000.png" 5
sleep 0.3
"$BIN/k10-render" "$WORK/torus.k10" --size 240x200 --samples 4 "${look[@]}" \
    --out "$WORK/ref.png" > "$LOGS/render.log" 2>&1 || fail "k10-render failed"
ae=$(compare -metric AE "$WORK/shots/k10-screenshot-000.png" "$WORK/ref.png" null: 2>&1)
[ "$ae" = 0 ] || fail "the converged window differs from k10-render --samples 4 in $ae pixels"

# A drag: moving frames are one pass; once still, the passes come again.
xdotool mousemove --window "$wid" 60 100 mousedown 1
for x in 80 100 120 140 160; do xdotool mousemove --window "$wid" "$x" 110; sleep 0.05; done
xdotool mouseup 1
wait_for_log display "refined to full quality" 10
wait_title "samples 4/4"
note "after the drag: $title"
xdotool key --window "$wid" q
for ((i = 0; i < 150; i++)); do kill -0 "$display" 2>/dev/null || break; sleep 0.02; done
kill -0 "$display" 2>/dev/null && fail "Q did not close the window"
wait "$display" || fail "the display exited with an error"
note "the still window converged to k10-render --samples 4, byte for byte"
