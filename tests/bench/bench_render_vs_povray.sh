#!/bin/bash
# K10 against POV-Ray on the same scene, same run, 2 threads, no antialiasing.
#   bench_render_vs_povray.sh BIN_DIR [MODEL.k10] [SIZES]
# MODEL defaults to the bunny from K10_DATA (built at --resolution 256) when present, else a
# generated blob of 3,000 balls; the level used is the one closest to 3,000 primitives.
# Prints, per size, both wall times (process start to image written) and trace-only times, the
# speed-up ratios (same run, same load) and the load average, since the machine may be shared.
# LEVEL=N overrides the level.
set -euo pipefail
BIN=${1:?usage: bench_render_vs_povray.sh BIN_DIR [MODEL.k10] [SIZES]}
MODEL=${2:-}
SIZES=${3:-"512 1024"}
VIEW=${VIEW:-30,20,2.2}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
command -v povray >/dev/null || { echo "povray is not installed"; exit 1; }
if [ -z "$MODEL" ]; then
    DATA=${K10_DATA:-$(cd "$(dirname "$0")/../../.." && pwd)/shared/data}
    if [ -f "$DATA/meshes/bunny00.off" ]; then
        MODEL=$TMP/bunny.k10
        echo "building the bunny at resolution 256 ..."
        "$BIN/k10-preprocess" build "$DATA/meshes/bunny00.off" --resolution 256 -o "$MODEL" --quiet
    else
        MODEL=$TMP/blob3000.k10
        "$BIN/k10-bench-render" --shape random --balls 3000 --save-model "$MODEL"
    fi
fi
LEVEL=${LEVEL:-$("$BIN/k10-preprocess" info "$MODEL" --json | python3 -c '
import json, sys
levels = json.load(sys.stdin)["levels"]
print(min(levels, key=lambda l: abs(l["primitives"] - 3000))["level"])')}
now_ms() { date +%s%N | awk "{ printf \"%.1f\", \$1 / 1e6 }"; }
for S in $SIZES; do
    "$BIN/k10-preprocess" export "$MODEL" --level "$LEVEL" --format pov --size "${S}x${S}" \
        --view "$VIEW" -o "$TMP/scene.pov" 2>/dev/null
    t0=$(now_ms)
    povray +I"$TMP/scene.pov" +O"$TMP/pov.png" +FN +W"$S" +H"$S" -D -A +WT2 >"$TMP/pov.log" 2>&1
    t1=$(now_ms)
    POV_TRACE=$(grep -A3 "Render Time" "$TMP/pov.log" | sed -n 's/.*Trace Time:.*(\([0-9.]*\) seconds).*/\1/p')
    t2=$(now_ms)
    "$BIN/k10-render" "$MODEL" --level "$LEVEL" --size "${S}x${S}" --view "$VIEW" --threads 2 \
        --out "$TMP/k10.png" --json >"$TMP/k10.json"
    t3=$(now_ms)
    python3 - "$TMP/k10.json" "$S" "$LEVEL" "$(echo "$t1 - $t0" | bc)" "$(echo "$t3 - $t2" | bc)" \
        "$POV_TRACE" "$(cut -d' ' -f1-3 /proc/loadavg)" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
size, level, pov_wall, k10_wall, pov_trace = sys.argv[2], sys.argv[3], float(sys.argv[4]), float(sys.argv[5]), float(sys.argv[6]) * 1000
rays = int(size) ** 2
print(f"{size}x{size} level {level} ({j['primitives']} primitives), 2 threads: "
      f"POV-Ray wall {pov_wall:.0f} ms (trace {pov_trace:.0f} ms, {rays / pov_trace / 1000:.2f} Mrays/s)  "
      f"K10 wall {k10_wall:.0f} ms (trace {j['trace_ms']:.1f} ms, {j['mrays_per_s']:.2f} Mrays/s)  "
      f"speed-up wall {pov_wall / k10_wall:.1f}x, trace {pov_trace / j['trace_ms']:.1f}x  "
      f"load {sys.argv[7]}")
PY
done
