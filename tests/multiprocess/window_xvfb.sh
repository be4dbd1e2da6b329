#!/usr/bin/env bash
# The window under a virtual X server (Xvfb, Mesa llvmpipe): it opens, shows the object (the
# screenshot is not blank), a scripted left drag (xdotool) changes the view, the title reports
# the level and clients, P saves a screenshot, [ changes the level, and Q closes it.
source "$(dirname "$0")/cluster_lib.bash" "$1"
for tool in Xvfb xdotool import convert; do
    command -v $tool > /dev/null || fail "$tool is missing (deploy/setup.sh installs xvfb, xdotool, imagemagick)"
done
make_model torus torus
start_server --model "$WORK/torus.k10" --tile 32
for i in 1 2; do start_client $i --model "$WORK/torus.k10"; done

# -displayfd picks a free display number and writes it once the server accepts connections.
Xvfb -displayfd 3 -screen 0 640x640x24 -nolisten tcp 3> "$WORK/display-number" \
    > "$LOGS/xvfb.log" 2>&1 &
PIDS+=($!)
for ((i = 0; i < 250; i++)); do [ -s "$WORK/display-number" ] && break; sleep 0.02; done
[ -s "$WORK/display-number" ] || fail "Xvfb did not start"
export DISPLAY=:$(cat "$WORK/display-number")
note "Xvfb on $DISPLAY"

start display "$BIN/k10-display" --server "$DISPLAY_EP" --size 400x400 --out "$WORK/shots"
display=$LAST_PID
wid=$(timeout 15 xdotool search --sync --name "^K10" | head -1)
[ -n "$wid" ] || fail "no K10 window appeared"

# not blank: the window is not one flat colour
stddev() { convert "$1" -format "%[fx:standard_deviation]" info:; }
shot() { import -window "$wid" "$1" 2> /dev/null; }
for ((i = 0; i < 50; i++)); do
    shot "$WORK/before.png"
    sd=$(stddev "$WORK/before.png")
    "$PY" -c "import sys; sys.exit(0 if float(sys.argv[1]) > 0.02 else 1)" "$sd" && break
    sleep 0.2
done
note "window standard deviation before the drag: $sd"
"$PY" -c "import sys; sys.exit(0 if float(sys.argv[1]) > 0.02 else 1)" "$sd" \
    || fail "the window stayed blank"
sleep 1 # let the full-quality frame settle

# drag_changes_view NAME BUTTON X0 Y0 Y "X1 X2 ...": a scripted drag with that mouse button must
# change more than 500 pixels of the window.
drag_changes_view() {
    local name=$1 button=$2 x0=$3 y0=$4 y=$5 xs=$6
    shot "$WORK/before-$name.png"
    xdotool mousemove --window "$wid" "$x0" "$y0" mousedown "$button"
    for x in $xs; do xdotool mousemove --window "$wid" "$x" "$y"; sleep 0.03; done
    xdotool mouseup "$button"
    sleep 1.5
    shot "$WORK/after-$name.png"
    changed=$(compare -metric AE -fuzz 2% "$WORK/before-$name.png" "$WORK/after-$name.png" null: 2>&1)
    note "pixels changed by the $name: $changed"
    [ "${changed%%.*}" -gt 500 ] 2>/dev/null || fail "the $name did not change the view ($changed pixels)"
}

# A left drag across the window: the arcball turns the object.
drag_changes_view drag 1 150 200 210 "170 190 210 230 250 270 290"

wait_for_log display "refined to full quality" 10
note "$(grep -o "refined to full quality.*" "$LOGS/display.log" | tail -1)"

# A right drag pans: the orbit centre slides (the view's pan leaves 0) and the view changes.
drag_changes_view pan 3 200 200 200 "190 180 170 160 150 140"
for ((i = 0; i < 50; i++)); do
    panx=$(grep -o "refined to full quality.*view [^)]*" "$LOGS/display.log" | tail -1 |
        sed 's/.*view //' | cut -d, -f4)
    [ -n "$panx" ] && "$PY" -c "import sys; sys.exit(0 if float(sys.argv[1]) > 0 else 1)" "$panx" && break
    sleep 0.2
done
note "pan x after dragging left: $panx radii"
"$PY" -c "import sys; sys.exit(0 if float(sys.argv[1]) > 0 else 1)" "${panx:-0}" \
    || fail "a left drag of the right button should slide the centre right (pan x $panx)"
title=$(xdotool getwindowname "$wid")
note "title: $title"
[[ "$title" == *"level 0"* && "$title" == *"2 clients"* && "$title" == *"fps"* ]] \
    || fail "the title lacks level/clients/fps"

# P saves a screenshot of the current frame.
xdotool key --window "$wid" p
wait_for_file "$WORK/shots/k10-screenshot-000.png" 5
# [ goes one level coarser when the model has several.
levels=$(sed -n 's/.*level [0-9]*\/\([0-9]*\).*/\1/p' <<< "$title")
if [ "${levels:-0}" -gt 0 ]; then
    xdotool key --window "$wid" bracketleft
    sleep 1
    wait_for_log display "refined to full quality" 10
note "$(grep -o "refined to full quality.*" "$LOGS/display.log" | tail -1)"
title=$(xdotool getwindowname "$wid")
    [[ "$title" == *"level 1/"* ]] || fail "[ did not select level 1: $title"
    note "after [: $title"
else
    note "single-level model: level keys not exercised"
fi

xdotool key --window "$wid" q
for ((i = 0; i < 150; i++)); do kill -0 "$display" 2>/dev/null || break; sleep 0.02; done
kill -0 "$display" 2>/dev/null && fail "Q did not close the window"
wait "$display" || fail "the display exited with an error"
note "window opened, showed the object, followed the drag and closed on Q"
