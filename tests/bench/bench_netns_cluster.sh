#!/usr/bin/env bash
# The cluster across network-namespace "hosts" on 1 Gbit/s tbf links (tests/multiprocess/
# netns_lib.bash; root), run on demand:
#   tests/bench/bench_netns_cluster.sh BIN_DIR [FRAMES] [WxH]      (default 8 frames, 1920x1080)
# Model: the bunny (K10_DATA, default ../shared/data) at resolution 256, its finest level with at
# most 1,000 balls; without the data a synth:genus2 level of at most 1,000 balls. (K10_BENCH_MODEL
# names a model file to use instead, with K10_BENCH_LEVEL.) Server, 2 clients x 1 thread and the
# headless display on four hosts; against k10-render --threads 2 on the same orbit. Prints
# frames/s of both and their ratio, bytes per frame on each link, and link utilisation.
here=$(cd "$(dirname "$0")" && pwd)
export K10_TEST_TIMEOUT=${K10_TEST_TIMEOUT:-1800}
source "$here/../multiprocess/cluster_lib.bash" "$1"
source "$here/../multiprocess/netns_lib.bash"
frames=${2:-8}
size=${3:-1920x1080}
netns_require

data=${K10_DATA:-$here/../../../shared/data}
if [ -n "${K10_BENCH_MODEL:-}" ]; then
    model=$K10_BENCH_MODEL
    level=${K10_BENCH_LEVEL:-0}
    what="$model level $level"
else
    if [ -f "$data/meshes/bunny00.off" ]; then
        input=$data/meshes/bunny00.off res=256
    else
        input=synth:genus2 res=96
    fi
    note "building $input at $res (K10_BENCH_MODEL=FILE skips this)"
    "$PREPROCESS" build "$input" --resolution "$res" -o "$WORK/model.k10" --quiet \
        > "$LOGS/preprocess.log" 2>&1 || fail "k10-preprocess build $input failed"
    model=$WORK/model.k10
    note "(to reuse it: K10_KEEP=1, then K10_BENCH_MODEL=$model)"
    "$PREPROCESS" info "$model" --json > "$WORK/info.json" || fail "k10-preprocess info failed"
    level=$(json_get "$WORK/info.json" 'min(l["level"] for l in d["levels"] if l["primitives"] <= 1000)') \
        || fail "no level with at most 1,000 balls"
    balls=$(json_get "$WORK/info.json" "[l['primitives'] for l in d['levels'] if l['level'] == $level][0]")
    what="$input at $res, level $level ($balls balls)"
fi

# k10-render_orbit: k10-render, 2 threads, the same orbit as the headless display; prints the
# summed trace time. Run before and after the cluster: the machine's load drifts (other users),
# so both are shown.
render_orbit() {
    local i az ms total=0
    for ((i = 0; i < frames; i++)); do
        az=$("$PY" -c "print(30 + 360.0 * $i / $frames)")
        ms=$("$BIN/k10-render" "$model" --level "$level" --size "$size" --view "$az,20,3" --threads 2 \
            --json --out "$WORK/r$i.png" 2> /dev/null | "$PY" -c 'import json,sys; print(json.load(sys.stdin)["trace_ms"])') \
            || fail "k10-render failed"
        total=$("$PY" -c "print($total + $ms)")
    done
    echo "$total"
}
trace_ms=$(render_orbit)

netns_bridge
netns_host server 10
netns_host client1 11
netns_host client2 12
netns_host display 13
srv=$(netns_ip server)
start server $(on_host server) "$BIN/k10-image-server" --clients "tcp://$srv:5599" \
    --display "tcp://$srv:5600" --model "$model" --insecure --tile 32
wait_for_log server 'serving clients' 30
for i in 1 2; do
    start "client$i" $(on_host "client$i") "$BIN/k10-raytracer" --server "tcp://$srv:5599" \
        --insecure --threads 1 --quiet
done
display() { # display OUT_DIR ENCODING
    in_host display timeout 1200 "$BIN/k10-display" --server "tcp://$srv:5600" --insecure \
        --headless --frames "$frames" --size "$size" --level "$level" --out "$1" --quiet \
        --encoding "$2" > "$LOGS/display.log" 2>&1 || fail "the display failed"
}
display "$WORK/warm" lz4 # the clients fetch the model and prepare the level
# One orbit per tile encoding, the compressed one and raw RGB8, in the same run.
declare -A before after
results=()
for enc in lz4 rgb8; do
    for h in server client1 client2 display; do before[$h]=$(netns_bytes $h); done
    t0=$(date +%s.%N)
    display "$WORK/out-$enc" "$enc"
    t1=$(date +%s.%N)
    for h in server client1 client2 display; do after[$h]=$(netns_bytes $h); done
    identical=0
    for ((i = 0; i < frames; i++)); do
        f=$(printf "%s/out-%s/frame_%04d.png" "$WORK" "$enc" $i)
        [ -f "$WORK/r$i.png" ] || continue
        [ "$(compare -metric AE "$f" "$WORK/r$i.png" null: 2>&1)" = 0 ] && identical=$((identical + 1))
    done
    results+=("$enc:$WORK/out-$enc/frames.json:$(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }'):$identical:$((after[server] - before[server])):$((after[client1] - before[client1])):$((after[client2] - before[client2])):$((after[display] - before[display]))")
done
trace_after_ms=$(render_orbit)
"$PY" - "$trace_ms,$trace_after_ms" "$frames" "$size" "$what" "$NETNS_RATE" "${results[@]}" << 'PYEOF'
import json, statistics, sys
traces = [float(t) for t in sys.argv[1].split(",")]
trace_ms = sum(traces) / len(traces)
n, size, what, rate = int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5]
bps = {"1gbit": 1e9}.get(rate, None)
w, h = map(int, size.split("x"))
single_fps = 1000.0 * n / trace_ms
print(f"{what}, {size}, {n} orbit frames, links {rate} (tbf), 2 clients x 1 thread")
print(f"k10-render --threads 2:        {single_fps:7.3f} frames/s (before the cluster {1000.0 * n / traces[0]:.3f}, after {1000.0 * n / traces[1]:.3f})")
print(f"raw RGB8 pixels per frame:     {3 * w * h:,} bytes")
raw_display = None
rows = []
for r in sys.argv[6:]:
    enc, path, wall, identical, *link_bytes = r.split(":")
    wall, identical = float(wall), int(identical)
    links = dict(zip(["server", "client1", "client2", "display"], map(int, link_bytes)))
    fr = json.load(open(path))["frames"]
    full = [f["display_ms"] for f in fr]
    cluster_fps = 1000.0 * n / sum(full)
    wire = statistics.mean(f.get("wire_bytes", 0) for f in fr)
    print(f"--- tile encoding {enc}")
    print(f"cluster over the namespaces:   {cluster_fps:7.3f} frames/s (camera change to complete frame, median {statistics.median(full):.0f} ms)")
    print(f"cluster / k10-render:          {100 * cluster_fps / single_fps:6.1f} %")
    print(f"tile bytes to the display per frame (FrameStats): {wire:12,.0f}")
    for name, b in links.items():
        util = f", {100 * 8 * b / wall / bps:5.1f} % of the link over {wall:.1f} s" if bps else ""
        print(f"link {name:8s} bytes/frame:  {b / n:12,.0f} (both directions){util}")
    print(f"frames identical to k10-render: {identical}/{n}")
    rows.append((enc, links["display"] / n))
d = dict(rows)
if "lz4" in d and "rgb8" in d and d["rgb8"] > 0:
    print(f"display link, compressed / raw: {d['lz4'] / d['rgb8']:.3f} (target <= 1/3)")
PYEOF
