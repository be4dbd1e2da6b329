#!/usr/bin/env bash
# End-to-end comparison (issue 5), run on demand:
#   tests/bench/bench_cluster_vs_render.sh BIN_DIR MODEL.k10 [LEVEL] [FRAMES] [WxH]
# The same orbit of FRAMES views rendered by k10-render --threads 2 (one process) and by the
# cluster (image server + 2 clients x 1 thread + headless display). Prints both frame rates,
# their ratio, and the cluster's time from a camera change to the first tile and to the whole
# frame as the display sees them. K10_SERVER_ARGS adds image server flags (e.g. "--spot-check 0
# --probation-tiles 0", to measure what the spot checks cost).
set -u
bin=$(cd "$1" && pwd)
model=$2
level=${3:-0}
frames=${4:-12}
size=${5:-512x512}
py=python3
[ -x /usr/bin/python3 ] && py=/usr/bin/python3
work=$(mktemp -d "${TMPDIR:-/tmp}/k10-e2e.XXXXXX")
pids=()
cleanup() {
    for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done
    sleep 0.3
    for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; done
    wait 2>/dev/null
    rm -rf "$work"
}
trap cleanup EXIT

trace_ms=0
for ((i = 0; i < frames; i++)); do
    az=$("$py" -c "print(30 + 360.0 * $i / $frames)")
    ms=$("$bin/k10-render" "$model" --level "$level" --size "$size" --view "$az,20,3" --threads 2 \
        --json --out "$work/r$i.png" 2> /dev/null | "$py" -c 'import json,sys; print(json.load(sys.stdin)["trace_ms"])') \
        || { echo "k10-render failed" >&2; exit 1; }
    trace_ms=$("$py" -c "print($trace_ms + $ms)")
done

"$bin/k10-image-server" --clients "ipc://$work/c.sock" --display "ipc://$work/d.sock" \
    --model "$model" --tile 32 --quiet ${K10_SERVER_ARGS:-} > "$work/server.log" 2>&1 &
pids+=($!)
for c in 1 2; do
    "$bin/k10-raytracer" --server "ipc://$work/c.sock" --model "$model" --threads 1 --quiet \
        > "$work/client$c.log" 2>&1 &
    pids+=($!)
done
# One extra first frame lets the clients prepare the level before timing starts.
"$bin/k10-display" --server "ipc://$work/d.sock" --headless --frames "$frames" --size "$size" \
    --level "$level" --out "$work/warm" --quiet > /dev/null 2>&1 || { echo "cluster failed" >&2; exit 1; }
"$bin/k10-display" --server "ipc://$work/d.sock" --headless --frames "$frames" --size "$size" \
    --level "$level" --out "$work/out" --quiet > /dev/null 2>&1 || { echo "cluster failed" >&2; exit 1; }
identical=0
for ((i = 0; i < frames; i++)); do
    f=$(printf "%s/out/frame_%04d.png" "$work" $i)
    [ "$(compare -metric AE "$f" "$work/r$i.png" null: 2>&1)" = 0 ] && identical=$((identical + 1))
done
"$py" - "$work/out/frames.json" "$trace_ms" "$frames" "$identical" "$size" "$level" <<'PYEOF'
import json, statistics, sys
d = json.load(open(sys.argv[1]))
trace_ms, n, identical = float(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
fr = d["frames"]
full = [f["display_ms"] for f in fr]
first = [f["display_first_tile_ms"] for f in fr]
single_fps = 1000.0 * n / trace_ms
cluster_fps = 1000.0 * n / sum(full)
print(f"size {sys.argv[5]}, level {sys.argv[6]}, {n} orbit frames")
print(f"k10-render --threads 2:       {single_fps:7.2f} frames/s ({trace_ms / n:.1f} ms/frame trace time)")
print(f"cluster 2 clients x 1 thread: {cluster_fps:7.2f} frames/s ({sum(full) / n:.1f} ms/frame, camera change to complete frame)")
print(f"cluster / single-process:     {100 * cluster_fps / single_fps:6.1f} %")
print(f"camera change -> first tile:  median {statistics.median(first):.1f} ms, max {max(first):.1f} ms")
print(f"camera change -> full frame:  median {statistics.median(full):.1f} ms, max {max(full):.1f} ms")
print(f"frames identical to k10-render: {identical}/{n}")
PYEOF
