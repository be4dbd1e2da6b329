#!/usr/bin/env bash
# The frame-budget level of detail (issue 15 item 2), run on demand:
#   tests/bench/bench_level_budget.sh BIN_DIR MODEL.k10 [FPS] [FRAMES] [LEVEL]
# A cluster on this machine (image server + 2 clients x 1 thread) and the headless display
# driving an orbit of FRAMES views with --fps FPS, at 512x512 and 1920x1080. Prints, per size:
# the frames/s of the full-quality orbit (no budget) for comparison, the frames/s held while
# moving, the time from the last motion to the full-quality frame, and the level and size the
# budget chose over time.
set -u
bin=$(cd "$1" && pwd)
model=$2
fps=${3:-30}
frames=${4:-60}
level=${5:-0}
py=python3
[ -x /usr/bin/python3 ] && py=/usr/bin/python3
work=$(mktemp -d "${TMPDIR:-/tmp}/k10-budget.XXXXXX")
pids=()
cleanup() {
    for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done
    sleep 0.3
    for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; done
    wait 2>/dev/null
    rm -rf "$work"
}
trap cleanup EXIT
"$bin/k10-image-server" --clients "ipc://$work/c.sock" --display "ipc://$work/d.sock" \
    --model "$model" --tile 32 --quiet > "$work/server.log" 2>&1 &
pids+=($!)
for c in 1 2; do
    "$bin/k10-raytracer" --server "ipc://$work/c.sock" --model "$model" --threads 1 --quiet \
        > "$work/client$c.log" 2>&1 &
    pids+=($!)
done
display() { "$bin/k10-display" --server "ipc://$work/d.sock" --headless --quiet "$@" > /dev/null 2>&1; }
display --frames 1 --out "$work/warm" || { echo "cluster failed" >&2; exit 1; }
for size in ${SIZES:-512x512 1920x1080}; do
    display --frames 8 --size "$size" --level "$level" --out "$work/full-$size" || { echo "full orbit failed" >&2; exit 1; }
    display --frames "$frames" --size "$size" --level "$level" --fps "$fps" --out "$work/budget-$size" \
        || { echo "driven orbit failed" >&2; exit 1; }
    "$py" - "$work/full-$size/frames.json" "$work/budget-$size/frames.json" "$size" "$fps" <<'PYEOF'
import json, sys
full, budget = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
size, fps = sys.argv[3], float(sys.argv[4])
fr = full["frames"]
full_fps = 1000.0 * len(fr) / sum(f["display_ms"] for f in fr)
b = budget["budget"]
moving = budget["frames"][:-1]
print(f"{size}: full quality {full_fps:.1f} frames/s; --fps {fps:g}: {b['fps_held']:.1f} frames/s "
      f"held over {len(moving)} moving frames; full quality {b['still_after_motion_ms']:.0f} ms "
      f"after the last motion")
step = max(1, len(moving) // 12)
print("  frame: level t, width x height, display ms")
for i in list(range(0, len(moving), step)) + [len(budget["frames"]) - 1]:
    f = budget["frames"][i]
    print(f"  {f['file']:>16}: t={f['level']:<5} {f['size'][0]}x{f['size'][1]} {f['display_ms']:.1f} ms")
PYEOF
done
