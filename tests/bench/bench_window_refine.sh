#!/usr/bin/env bash
# The window's time from the last motion to the full-quality frame (issue 15 item 2), run on
# demand under a virtual X server (Xvfb, Mesa llvmpipe) with a cluster on this machine (image
# server + 2 clients x 1 thread, as tests/bench/bench_level_budget.sh):
#   tests/bench/bench_window_refine.sh MODEL.k10 [DRAGS] BIN_DIR [BIN_DIR...]
# For each window size (512x512, 1920x1080; SIZES="..." to choose) and each BIN_DIR in turn (two
# builds compared side by side in one run), DRAGS scripted drags (xdotool, about 0.4 s each, then
# 1.2 s still). Prints per build the median, minimum and maximum of the window's own figure
# ("refined to full quality N ms after the motion stopped") and the display's CPU seconds.
set -u
model=$(realpath "$1")
drags=${2:-6}
shift 2
bins=()
for b in "$@"; do bins+=("$(cd "$b" && pwd)"); done
for tool in Xvfb xdotool; do
    command -v $tool > /dev/null || { echo "$tool is missing (deploy/setup.sh installs it)" >&2; exit 77; }
done
py=python3
[ -x /usr/bin/python3 ] && py=/usr/bin/python3
work=$(mktemp -d "${TMPDIR:-/tmp}/k10-refine.XXXXXX")
pids=()
cleanup() {
    for p in "${pids[@]}"; do kill -TERM "$p" 2> /dev/null; done
    sleep 0.3
    for p in "${pids[@]}"; do kill -KILL "$p" 2> /dev/null; done
    wait 2> /dev/null
    rm -rf "$work"
}
trap cleanup EXIT
Xvfb -displayfd 3 -screen 0 1920x1080x24 -nolisten tcp 3> "$work/display-number" \
    > "$work/xvfb.log" 2>&1 &
pids+=($!)
for ((i = 0; i < 250; i++)); do [ -s "$work/display-number" ] && break; sleep 0.02; done
[ -s "$work/display-number" ] || { echo "Xvfb did not start" >&2; exit 1; }
export DISPLAY=:$(cat "$work/display-number")

run=0
for size in ${SIZES:-512x512 1920x1080}; do
    w=${size%x*} h=${size#*x}
    for bin in "${bins[@]}"; do
        run=$((run + 1))
        dir=$work/run$run
        mkdir -p "$dir"
        cluster=()
        "$bin/k10-image-server" --clients "ipc://$dir/c.sock" --display "ipc://$dir/d.sock" \
            --model "$model" --tile 32 --quiet > "$dir/server.log" 2>&1 &
        cluster+=($!)
        for c in 1 2; do
            "$bin/k10-raytracer" --server "ipc://$dir/c.sock" --model "$model" --threads 1 \
                --quiet > "$dir/client$c.log" 2>&1 &
            cluster+=($!)
        done
        pids+=("${cluster[@]}")
        "$bin/k10-display" --server "ipc://$dir/d.sock" --size "$size" > "$dir/display.log" 2>&1 &
        display=$!
        pids+=($display)
        wid=$(timeout 30 xdotool search --sync --name "^K10" | head -1)
        [ -n "$wid" ] || { echo "no K10 window appeared ($bin)" >&2; exit 1; }
        sleep 3 # the first full frame and the clients' level preparation
        cpu0=$(awk '{print $14 + $15}' "/proc/$display/stat")
        for ((d = 0; d < drags; d++)); do
            y=$((h / 2))
            xdotool mousemove --window "$wid" $((w / 3)) "$y" mousedown 1
            for ((k = 1; k <= 12; k++)); do
                xdotool mousemove --window "$wid" $((w / 3 + k * w / 40)) $((y + k * (d % 3 - 1) * 2))
                sleep 0.03
            done
            xdotool mouseup 1
            sleep 1.2
        done
        cpu1=$(awk '{print $14 + $15}' "/proc/$display/stat")
        xdotool key --window "$wid" q 2> /dev/null
        for ((i = 0; i < 100; i++)); do kill -0 "$display" 2> /dev/null || break; sleep 0.05; done
        kill "${cluster[@]}" "$display" 2> /dev/null
        wait "${cluster[@]}" "$display" 2> /dev/null
        "$py" - "$dir/display.log" "$size" "$bin" "$(( cpu1 - cpu0 ))" "$(getconf CLK_TCK)" <<'PYEOF'
import re, statistics, sys
log, size, binary, ticks, hz = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5])
ms = [float(m) for m in re.findall(r"refined to full quality (\d+) ms", open(log).read())]
if not ms:
    print(f"{size} {binary}: no refined frame logged"); sys.exit(0)
print(f"{size} {binary}: refined {statistics.median(ms):.0f} ms after the motion (median of "
      f"{len(ms)}; min {min(ms):.0f}, max {max(ms):.0f}); display CPU {ticks / hz:.2f} s over the drags")
PYEOF
    done
done
