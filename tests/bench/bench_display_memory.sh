#!/usr/bin/env bash
# Display and server memory over a long headless run (issue 13: the display grew about 3 KB a
# frame). Usage: bench_display_memory.sh BIN_DIR [FRAMES] [SIZE]
# Prints the RSS of both after the first tenth of the frames and at the end, and the growth
# per frame. K10_DISPLAY_BIN=PATH measures another display binary against the same cluster.
set -u
bin=$(cd "${1:?usage: bench_display_memory.sh BIN_DIR [FRAMES] [SIZE]}" && pwd)
frames=${2:-2000}
size=${3:-64x64}
work=$(mktemp -d "${TMPDIR:-/tmp}/k10-bench-mem.XXXXXX")
pids=()
trap 'for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done; wait 2>/dev/null; rm -rf "$work"' EXIT
"$bin/k10-preprocess" build synth:torus --resolution 32 -o "$work/m.k10" --quiet || exit 1
"$bin/k10-image-server" --clients "ipc://$work/c.sock" --display "ipc://$work/d.sock" \
    --model "$work/m.k10" --tile 32 > "$work/server.log" 2>&1 &
server=$!
pids+=($server)
for i in 1 2; do
    "$bin/k10-raytracer" --server "ipc://$work/c.sock" --model "$work/m.k10" > "$work/c$i.log" 2>&1 &
    pids+=($!)
done
"${K10_DISPLAY_BIN:-$bin/k10-display}" --server "ipc://$work/d.sock" --headless --frames "$frames" --size "$size" \
    --out "$work/out" > "$work/display.log" 2>&1 &
display=$!
pids+=($display)
rss() { awk '/^VmRSS/ {print $2}' "/proc/$1/status" 2>/dev/null; }
done_frames() { ls "$work/out" 2>/dev/null | grep -c '^frame_'; }
early_d="" early_s="" last_d="" last_s="" early_at=0 last_at=0
while kill -0 "$display" 2>/dev/null; do
    n=$(done_frames)
    d=$(rss "$display") s=$(rss "$server")
    if [ -z "$early_d" ] && [ "$n" -ge $((frames / 10)) ]; then early_d=$d early_s=$s early_at=$n; fi
    [ -n "$d" ] && { last_d=$d last_s=$s last_at=$n; }
    sleep 0.2
done
wait "$display" || { echo "display failed: $(tail -n 3 "$work/display.log")"; exit 1; }
span=$((last_at - early_at))
echo "frames $frames at $size: display RSS ${early_d} kB at frame $early_at, ${last_d} kB at frame $last_at;" \
     "server ${early_s} kB -> ${last_s} kB"
python3 -c "import sys; d,s,n=map(float,sys.argv[1:]); print('growth per frame: display %.2f kB, server %.2f kB over %d frames' % (d/max(n,1), s/max(n,1), n))" \
    "$((last_d - early_d))" "$((last_s - early_s))" "$span"
