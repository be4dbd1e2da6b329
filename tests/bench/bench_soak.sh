#!/usr/bin/env bash
# Soak benchmark (issue 13): N ray-tracer client processes on this machine, killed (-9) and
# started again at random while the headless display renders an orbit of F frames. Reports the
# frames lost (not completed), the frames wrong (not pixel-identical to k10-render's image of the
# same view), and the RSS of the server and the display after the first tenth of the frames, at
# the end and at most, with the growth. Not part of ctest (minutes at the default size).
# Usage: tests/bench/bench_soak.sh BIN_DIR [CLIENTS] [FRAMES] [SIZE]   (defaults 64 2000 160x160)
# Environment: K10_SOAK_CHURN_MS mean time between churn events (default 150), K10_SOAK_SEED
# (default 1), K10_SOAK_KEEP=1 keeps the work folder, K10_SERVER_ARGS extra server flags.
set -u
usage="usage: bench_soak.sh BIN_DIR [CLIENTS] [FRAMES] [SIZE]"
bin=$(cd "${1:?$usage}" && pwd) || exit 2
clients=${2:-64}
frames=${3:-2000}
size=${4:-160x160}
churn_ms=${K10_SOAK_CHURN_MS:-150}
RANDOM=${K10_SOAK_SEED:-1}
[[ "$clients" =~ ^[0-9]+$ ]] && [ "$clients" -ge 2 ] || { echo "$usage (CLIENTS >= 2)" >&2; exit 2; }
[[ "$frames" =~ ^[0-9]+$ ]] && [ "$frames" -ge 10 ] || { echo "$usage (FRAMES >= 10)" >&2; exit 2; }
for tool in k10-preprocess k10-image-server k10-raytracer k10-display k10-render; do
    [ -x "$bin/$tool" ] || { echo "bench_soak: $bin/$tool is not built" >&2; exit 2; }
done
work=$(mktemp -d "${TMPDIR:-/tmp}/k10-soak.XXXXXX")
declare -A client_pid=() # slot -> pid
server="" display=""
cleanup() {
    local p
    for p in "${client_pid[@]}" $display $server; do kill -KILL "$p" 2>/dev/null; done
    wait 2>/dev/null
    if [ "${K10_SOAK_KEEP:-0}" = 1 ]; then echo "bench_soak: work folder kept: $work"; else rm -rf "$work"; fi
}
trap cleanup EXIT
say() { echo "bench_soak: $*"; }

"$bin/k10-preprocess" build synth:torus --resolution 32 -o "$work/m.k10" --quiet \
    || { say "k10-preprocess failed"; exit 1; }
# shellcheck disable=SC2086 # K10_SERVER_ARGS is a list of flags
"$bin/k10-image-server" --clients "ipc://$work/c.sock" --display "ipc://$work/d.sock" \
    --model "$work/m.k10" --tile 16 ${K10_SERVER_ARGS:-} > "$work/server.log" 2>&1 &
server=$!
for _ in $(seq 1 250); do grep -q 'serving clients' "$work/server.log" && break; sleep 0.02; done
started=0
start_client() { # SLOT
    "$bin/k10-raytracer" --server "ipc://$work/c.sock" --model "$work/m.k10" --threads 1 \
        >> "$work/client$1.log" 2>&1 &
    client_pid[$1]=$!
    disown "$!" # killed on purpose: no job notices from bash
    started=$((started + 1))
}
for ((i = 0; i < clients; i++)); do start_client "$i"; done
for _ in $(seq 1 1500); do
    [ "$(grep -c ' joined ' "$work/server.log")" -ge "$clients" ] && break
    sleep 0.02
done
say "$(grep -c ' joined ' "$work/server.log") of $clients clients joined"

t0=$(date +%s.%N)
"$bin/k10-display" --server "ipc://$work/d.sock" --headless --frames "$frames" --size "$size" \
    --frame-timeout 30 --out "$work/out" > "$work/display.log" 2>&1 &
display=$!
rss() { awk '/^VmRSS/ {print $2}' "/proc/$1/status" 2>/dev/null; }
done_frames() { find "$work/out" -maxdepth 1 -name 'frame_*.png' 2>/dev/null | wc -l; }
early_d="" early_s="" last_d=0 last_s=0 max_d=0 max_s=0
kills=0 joins=0
next_churn=0
now_ms() { echo $(($(date +%s%N) / 1000000)); }
while kill -0 "$display" 2>/dev/null; do
    n=$(done_frames)
    d=$(rss "$display") s=$(rss "$server")
    if [ -n "$d" ] && [ -n "$s" ]; then
        [ -z "$early_d" ] && [ "$n" -ge $((frames / 10)) ] && { early_d=$d early_s=$s; }
        last_d=$d last_s=$s
        [ "$d" -gt "$max_d" ] && max_d=$d
        [ "$s" -gt "$max_s" ] && max_s=$s
    fi
    t=$(now_ms)
    if [ "$t" -ge "$next_churn" ]; then
        # A churn event: kill a random client (-9, no bye), and start one in a free slot; now and
        # then only one of the two, keeping between half and all of the clients alive.
        alive=()
        for slot in "${!client_pid[@]}"; do
            if kill -0 "${client_pid[$slot]}" 2>/dev/null; then alive+=("$slot"); else unset "client_pid[$slot]"; fi
        done
        r=$((RANDOM % 4))
        if [ "${#alive[@]}" -gt $((clients / 2)) ] && [ "$r" != 0 ]; then
            victim=${alive[$((RANDOM % ${#alive[@]}))]}
            kill -KILL "${client_pid[$victim]}" 2>/dev/null && kills=$((kills + 1))
            unset "client_pid[$victim]"
        fi
        if [ "${#client_pid[@]}" -lt "$clients" ] && [ "$r" != 1 ]; then
            for ((slot = 0; slot < clients; slot++)); do
                [ -z "${client_pid[$slot]:-}" ] && { start_client "$slot"; joins=$((joins + 1)); break; }
            done
        fi
        next_churn=$((t + RANDOM % (2 * churn_ms + 1)))
    fi
    sleep 0.1
done
rc=0
wait "$display" || rc=$?
t1=$(date +%s.%N)
completed=$(done_frames)
lost=$((frames - completed))
say "display exit $rc after $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }') s: $completed of $frames frames; $kills clients killed (-9), $joins started again"
[ "$rc" = 0 ] || say "display log: $(tail -n 2 "$work/display.log")"

# Wrong frames: each frame against k10-render's image of its view (PNG bytes first; pixels by
# ImageMagick's compare when the bytes differ).
wrong=0 checked=0
if [ -f "$work/out/frames.json" ]; then
    python3 - "$work/out/frames.json" > "$work/specs" << 'PYEOF'
import json, sys
for f in json.load(open(sys.argv[1]))["frames"]:
    view = ",".join(repr(float(v)) for v in f["view"])
    print(f["file"], "--view", view, "--level", f["level"], "--mode", f["mode"],
          "--size", "%dx%d" % tuple(f["size"]))
PYEOF
    while read -r file args; do
        # shellcheck disable=SC2086 # the flags of one frame
        "$bin/k10-render" "$work/m.k10" $args --threads 2 --out "$work/ref.png" > /dev/null 2>&1 \
            || { say "k10-render $args failed"; wrong=$((wrong + 1)); continue; }
        checked=$((checked + 1))
        cmp -s "$work/out/$file" "$work/ref.png" && continue
        ae=$(compare -metric AE "$work/out/$file" "$work/ref.png" null: 2>&1)
        [ "$ae" = 0 ] || { wrong=$((wrong + 1)); say "$file differs from k10-render in $ae pixels"; }
    done < "$work/specs"
fi
requeued=$(grep -o '[0-9]* re-queued' "$work/server.log" | awk '{ s += $1 } END { print s + 0 }')
liars=$(grep -c 'dropped as a liar' "$work/server.log")
figures=$(python3 -c "
import json, sys
d = json.load(open(sys.argv[1])); f = d['frames']
ms = sorted(x['display_ms'] for x in f)
print('%d jobs re-issued after their deadline; frame median %.0f ms, slowest %.0f ms' % (
    d.get('server_jobs_expired', 0), ms[len(ms) // 2], ms[-1]))" "$work/out/frames.json" 2>/dev/null)
say "frames: $lost lost, $wrong wrong of $checked compared with k10-render; $requeued tiles re-queued from dropped clients; ${figures:-no frames.json}; $liars clients taken for liars"
say "RSS server: ${early_s:-?} kB at frame $((frames / 10)), $last_s kB at the end (max $max_s), growth $((last_s - ${early_s:-0})) kB"
say "RSS display: ${early_d:-?} kB at frame $((frames / 10)), $last_d kB at the end (max $max_d), growth $((last_d - ${early_d:-0})) kB"
[ "$rc" = 0 ] && [ "$lost" = 0 ] && [ "$wrong" = 0 ]
