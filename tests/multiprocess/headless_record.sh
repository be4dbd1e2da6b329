#!/usr/bin/env bash
# Issue 15 items 5 and 7 in the headless mode: --record writes the orbit as an MP4 beside the
# PNGs (ffprobe counts its frames), a y-up view with a roll (--up y --view ...,fit,0,0,20) is
# recorded in frames.json and every frame equals k10-render of it; an unwritable --record path,
# a non-MP4 name and a missing ffmpeg are one line and exit 2 before anything is rendered.
source "$(dirname "$0")/cluster_lib.bash" "$1"
command -v ffprobe > /dev/null || skip "ffprobe is missing (deploy/setup.sh installs ffmpeg)"
make_model torus torus 32
start_server --model "$WORK/torus.k10" --tile 32
start_client 1 --model "$WORK/torus.k10"
wait_for_clients 1
headless "$WORK/out" --frames 6 --size 96x80 --up y --view 10,25,fit,0,0,20 --record "$WORK/out/orbit.mp4"
frames=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames \
    -of csv=p=0 "$WORK/out/orbit.mp4")
[ "$frames" = 6 ] || fail "the orbit video has $frames frames, expected 6"
[ "$(json_get "$WORK/out/frames.json" 'd["frames"][0]["up"]')" = y ] || fail "frames.json lacks up y"
[ "$(json_get "$WORK/out/frames.json" 'd["frames"][0]["view"][5]')" = 20.0 ] || fail "frames.json lacks the roll"
check_identical "$WORK/torus.k10" "$WORK/out"

# bad_record NAME PATTERN ARGS...: exit 2 with one line naming the problem, no frames written.
bad_record() {
    local name=$1 pattern=$2 rc
    shift 2
    "$@" > "$LOGS/$name.log" 2>&1
    rc=$?
    [ "$rc" = 2 ] || fail "$name: exit $rc, expected 2: $(cat "$LOGS/$name.log")"
    grep -q -- "$pattern" "$LOGS/$name.log" || fail "$name: no '$pattern' in $(cat "$LOGS/$name.log")"
    [ ! -e "$WORK/$name/frame_0000.png" ] || fail "$name: frames were written"
}
bad_record unwritable "does not exist" "$BIN/k10-display" --server "$DISPLAY_EP" --headless \
    --out "$WORK/unwritable" --frames 2 --record /nonexistent/dir/a.mp4
bad_record notmp4 "name it \*.mp4" "$BIN/k10-display" --server "$DISPLAY_EP" --headless \
    --out "$WORK/notmp4" --frames 2 --record "$WORK/a.avi"
bad_record noffmpeg "ffmpeg is not installed" env PATH=/nonexistent "$BIN/k10-display" \
    --server "$DISPLAY_EP" --headless --out "$WORK/noffmpeg" --frames 2 --record "$WORK/a.mp4"
note "orbit MP4 of $frames frames; bad --record paths refused"
