#!/usr/bin/env bash
# The window's HUD, camera keys and recordings under a virtual X server (Xvfb, Mesa llvmpipe),
# driven by xdotool: Tab shows the HUD and changes the picture only inside the HUD's region; a
# zoom then F (fit) gives back exactly the framed first view, and so does a drag then R (reset);
# a click on the HUD's level slider changes the level; V starts and stops a recording that
# ffprobe reads as an MP4 with the expected frame count; H shows the help on screen; with
# --frames N the window first writes the orbit (PNGs and frames.json, equal to k10-render).
source "$(dirname "$0")/cluster_lib.bash" "$1"
for tool in Xvfb xdotool import convert compare ffmpeg ffprobe; do
    command -v $tool > /dev/null || fail "$tool is missing (deploy/setup.sh installs xvfb, xdotool, imagemagick, ffmpeg)"
done
make_model torus torus 40
start_server --model "$WORK/torus.k10" --tile 32
for i in 1 2; do start_client $i --model "$WORK/torus.k10"; done

Xvfb -displayfd 3 -screen 0 640x640x24 -nolisten tcp 3> "$WORK/display-number" \
    > "$LOGS/xvfb.log" 2>&1 &
PIDS+=($!)
for ((i = 0; i < 250; i++)); do [ -s "$WORK/display-number" ] && break; sleep 0.02; done
[ -s "$WORK/display-number" ] || fail "Xvfb did not start"
export DISPLAY=:$(cat "$WORK/display-number")

# --frames on a desktop: the window plays the orbit and writes it as --headless would.
start display "$BIN/k10-display" --server "$DISPLAY_EP" --size 400x400 --out "$WORK/shots" \
    --record-fps 20 --frames 3
display=$LAST_PID
wid=$(timeout 15 xdotool search --sync --name "^K10" | head -1)
[ -n "$wid" ] || fail "no K10 window appeared"
wait_for_file "$WORK/shots/frames.json" 30
[ "$(json_get "$WORK/shots/frames.json" 'len(d["frames"])')" = 3 ] || fail "the window's orbit lacks frames"
check_identical "$WORK/torus.k10" "$WORK/shots"
grep -q "3 frames written to" "$LOGS/display.log" || fail "no message on the terminal for the orbit"
sleep 4.2 # the on-screen message "3 frames written to ..." lasts 4 s

shot() { import -window "$wid" "$1" 2> /dev/null; }
# differing A B: pixels that differ (beyond 2 %).
differing() { local n; n=$(compare -metric AE -fuzz 2% "$1" "$2" null: 2>&1); echo "${n%%.*}"; }
# settle NAME: waits until two shots 0.4 s apart agree, leaves the last in NAME.png.
settle() {
    local i
    shot "$WORK/$1.png"
    for ((i = 0; i < 40; i++)); do
        sleep 0.4
        shot "$WORK/$1-next.png"
        [ "$(differing "$WORK/$1.png" "$WORK/$1-next.png")" = 0 ] && return 0
        mv "$WORK/$1-next.png" "$WORK/$1.png"
    done
    fail "the window did not settle for $1"
}
for ((i = 0; i < 50; i++)); do
    shot "$WORK/first.png"
    sd=$(convert "$WORK/first.png" -format "%[fx:standard_deviation]" info:)
    "$PY" -c "import sys; sys.exit(0 if float(sys.argv[1]) > 0.02 else 1)" "$sd" && break
    sleep 0.2
done
settle home

# Tab: the HUD appears, and only its region (the panel at the top left) changes.
xdotool key --window "$wid" Tab
sleep 1 # (the HUD's figures change from frame to frame: it never settles)
shot "$WORK/hud.png"
changed=$(differing "$WORK/home.png" "$WORK/hud.png")
[ "${changed:-0}" -gt 2000 ] || fail "Tab did not show the HUD ($changed pixels changed)"
compare -fuzz 2% "$WORK/home.png" "$WORK/hud.png" -compose Src -highlight-color white \
    -lowlight-color black "$WORK/hud-diff.png" 2> /dev/null
box=$(convert "$WORK/hud-diff.png" -format "%@" info:)
note "Tab changed $changed pixels, within $box"
read -r bw bh bx by <<< "$(sed 's/[x+]/ /g' <<< "$box")"
[ "$bx" -ge 4 ] && [ "$by" -ge 4 ] && [ $((bx + bw)) -le 320 ] && [ $((by + bh)) -le 400 ] \
    || fail "Tab changed pixels outside the HUD region ($box)"
xdotool key --window "$wid" Tab
settle nohud
[ "$(differing "$WORK/home.png" "$WORK/nohud.png")" = 0 ] || fail "Tab again did not hide the HUD"

# Zoom in with the wheel, then F: the fit from the same direction is the framed first view.
for k in 1 2 3; do xdotool click --window "$wid" 4; sleep 0.05; done
settle zoomed
[ "$(differing "$WORK/home.png" "$WORK/zoomed.png")" -gt 500 ] || fail "the wheel did not zoom"
xdotool key --window "$wid" f
settle fitted
[ "$(differing "$WORK/home.png" "$WORK/fitted.png")" = 0 ] \
    || fail "F did not frame the object as the first view ($(differing "$WORK/home.png" "$WORK/fitted.png") pixels differ)"
# A drag turns the object; R goes back home.
xdotool mousemove --window "$wid" 150 200 mousedown 1
for x in 170 190 210 230 250; do xdotool mousemove --window "$wid" "$x" 220; sleep 0.03; done
xdotool mouseup 1
settle turned
[ "$(differing "$WORK/home.png" "$WORK/turned.png")" -gt 500 ] || fail "the drag did not turn the view"
xdotool key --window "$wid" r
settle reset
[ "$(differing "$WORK/home.png" "$WORK/reset.png")" = 0 ] || fail "R did not reset the view"
note "wheel + F and drag + R both gave back the first view, pixel for pixel"

# H: the help on screen (and on the terminal).
xdotool key --window "$wid" h
settle help
[ "$(differing "$WORK/home.png" "$WORK/help.png")" -gt 2000 ] || fail "H showed no help on screen"
grep -q "F fit the object" "$LOGS/display.log" || fail "the help was not printed on the terminal"
xdotool key --window "$wid" h
settle nohelp

# The level slider (the HUD's first control, below two lines of figures).
title=$(xdotool getwindowname "$wid")
levels=$(sed -n 's/.*level [0-9]*\/\([0-9]*\).*/\1/p' <<< "$title")
[ "${levels:-0}" -ge 2 ] || fail "the test model should have several levels: $title"
xdotool key --window "$wid" Tab
sleep 0.5
xdotool mousemove --window "$wid" 25 84 mousedown 1
for x in 60 100 140 180 185; do xdotool mousemove --window "$wid" "$x" 84; sleep 0.05; done
xdotool mouseup 1
for ((i = 0; i < 50; i++)); do
    title=$(xdotool getwindowname "$wid")
    [[ "$title" == *"level $levels/$levels"* ]] && break
    sleep 0.2
done
note "after dragging the slider to its end: $title"
[[ "$title" == *"level $levels/$levels"* ]] || fail "the slider did not reach the coarsest level"

# V records what the window shows; V again stops and saves it.
xdotool key --window "$wid" v
sleep 2
xdotool key --window "$wid" v
video=$WORK/shots/k10-recording-000.mp4
wait_for_file "$video" 10
wait_for_log display "recording saved to" 10
frames=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames \
    -of csv=p=0 "$video")
note "V recorded $frames frames: $(grep -o "recording saved to.*" "$LOGS/display.log" | tail -1)"
[ "${frames:-0}" -ge 30 ] && [ "${frames:-0}" -le 80 ] || fail "the recording has $frames frames (expected about 2 s at 20/s)"
ls "$WORK/shots"/*.part 2> /dev/null && fail "a temporary recording was left behind"

xdotool key --window "$wid" q
for ((i = 0; i < 150; i++)); do kill -0 "$display" 2>/dev/null || break; sleep 0.02; done
kill -0 "$display" 2>/dev/null && fail "Q did not close the window"
wait "$display" || fail "the display exited with an error"
grep -o "HUD: .*" "$LOGS/display.log" | tail -1 | sed 's/^/  /'
# The HUD is cached: ImGui runs when what it shows changes, not on every frame drawn (the
# recording above drew every pass with the HUD on screen).
summary=$(grep -o "window: [0-9]* frames drawn.*" "$LOGS/display.log" | tail -1)
note "$summary"
read -r drawn imgui <<< "$(sed -n 's/window: \([0-9]*\) frames drawn.*ImGui \([0-9]*\) times.*/\1 \2/p' <<< "$summary")"
[ -n "$drawn" ] && [ -n "$imgui" ] || fail "no window summary in the log"
if [[ "$summary" == *"cached in a texture"* ]]; then
    [ "$imgui" -lt $((drawn / 2)) ] || fail "the cached HUD ran ImGui $imgui times for $drawn frames drawn"
fi
note "HUD, F, R, H, the slider and V work"
