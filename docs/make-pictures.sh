#!/usr/bin/env bash
# Makes every picture of docs/tutorial.md from the K10 tools themselves, into docs/pictures/.
# Usage: docs/make-pictures.sh [BUILD_BIN] (default build/bin). Needs the real data in
# ../shared/data (or K10_DATA), and Xvfb, xdotool and ImageMagick for the window pictures
# (deploy/setup.sh installs them). Takes a few minutes on 2 cores.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin=$(cd "${1:-$here/../build/bin}" && pwd)
data=${K10_DATA:-$here/../../shared/data}
out=$here/pictures
work=$(mktemp -d /tmp/k10-pictures.XXXXXX)
pids=()
cleanup() {
    local p
    for p in "${pids[@]}"; do kill "$p" 2> /dev/null || true; done
    for p in "${pids[@]}"; do wait "$p" 2> /dev/null || true; done
    rm -rf "$work"
}
trap cleanup EXIT
[ -f "$data/meshes/bunny00.off" ] || { echo "make-pictures: no $data/meshes/bunny00.off (set K10_DATA)" >&2; exit 2; }
mkdir -p "$out"
step() { echo "make-pictures: $*" >&2; }
# Writes a caption into a picture in place where a font is installed (DejaVu); else leaves it bare.
label() {
    local font=/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf
    [ -f "$font" ] || return 0
    convert "$1" -font "$font" -gravity south -fill white -pointsize 14 -annotate +0+6 "$2" "$1"
}

# 1. The models: a mesh (the bunny, y-up) and a medical volume (the liver, label 255).
step "building the bunny model"
"$bin/k10-preprocess" build "$data/meshes/bunny00.off" --resolution 96 -o "$work/bunny.k10" \
    --report "$work/bunny-report.json" --quiet
step "building the liver model"
"$bin/k10-preprocess" build "$data/volumes/liver.inr.gz" --label 255 \
    -o "$work/liver.k10" --quiet
"$bin/k10-preprocess" info "$work/bunny.k10" > "$work/bunny-info.txt"

# 2. The error plot of the bunny's levels.
"$bin/k10-preprocess" plot "$work/bunny.k10" -o "$out/bunny-errors.png"

# 3. The bunny at four levels (finest, two in between, coarsest), one strip.
levels=$(grep -c "^  level" "$work/bunny-info.txt")
last=$((levels - 1))
picks="0 $((last / 3)) $((2 * last / 3)) $last"
files=()
for l in $picks; do
    "$bin/k10-render" "$work/bunny.k10" --level "$l" --size 240x240 --out "$work/bunny-l$l.png" --quiet
    # A label where a font is installed (DejaVu, Debian's fonts-dejavu-core); else bare.
    font=/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf
    if [ -f "$font" ]; then
        convert "$work/bunny-l$l.png" -font "$font" -gravity south -fill white -pointsize 14 \
            -annotate +0+6 "level $l" "$work/bunny-l$l-label.png"
    else
        cp "$work/bunny-l$l.png" "$work/bunny-l$l-label.png"
    fi
    files+=("$work/bunny-l$l-label.png")
done
convert "${files[@]}" +append -strip -define png:compression-level=9 "$out/bunny-levels.png"

# 3b. A geomorph strip: the real level t from the second-coarsest level to the coarsest, where
# the removed balls fade into their parents (k10-render --level T).
from=$((last - 1))
files=()
for q in 00 25 50 75; do
    t="$from.$q"
    "$bin/k10-render" "$work/bunny.k10" --level "$t" --size 200x200 --out "$work/morph-$q.png" --quiet
    label "$work/morph-$q.png" "t = $t"
    files+=("$work/morph-$q.png")
done
"$bin/k10-render" "$work/bunny.k10" --level "$last" --size 200x200 --out "$work/morph-last.png" --quiet
label "$work/morph-last.png" "t = $last"
files+=("$work/morph-last.png")
convert "${files[@]}" +append -strip -define png:compression-level=9 "$out/bunny-geomorph.png"

# 4. The liver, framed by the default view (z-up volume).
"$bin/k10-render" "$work/liver.k10" --size 320x240 --out "$out/liver.png" --quiet
"$bin/k10-render" "$work/liver.k10" --mode union --size 320x240 --out "$out/liver-union.png" --quiet

# 5. The cluster view with the HUD: server, 2 clients, the window under Xvfb, Tab, a screenshot.
for tool in Xvfb xdotool import; do
    command -v $tool > /dev/null || { echo "make-pictures: $tool missing: no HUD picture" >&2; exit 2; }
done
"$bin/k10-image-server" --clients "ipc://$work/c.sock" --display "ipc://$work/d.sock" \
    --model "$work/bunny.k10" > "$work/server.log" 2>&1 &
pids+=($!)
for i in 1 2; do
    "$bin/k10-raytracer" --server "ipc://$work/c.sock" --model "$work/bunny.k10" --threads 1 \
        > "$work/client$i.log" 2>&1 &
    pids+=($!)
done
Xvfb -displayfd 3 -screen 0 800x600x24 -nolisten tcp 3> "$work/display-number" > /dev/null 2>&1 &
pids+=($!)
for ((i = 0; i < 250; i++)); do [ -s "$work/display-number" ] && break; sleep 0.02; done
export DISPLAY=:$(cat "$work/display-number")
"$bin/k10-display" --server "ipc://$work/d.sock" --size 640x480 --level 2 --out "$work" \
    > "$work/display.log" 2>&1 &
pids+=($!)
wid=$(timeout 20 xdotool search --sync --name "^K10" | head -1)
sleep 3
xdotool key --window "$wid" Tab
sleep 2
import -window "$wid" -strip "$out/hud.png"
xdotool key --window "$wid" q
sleep 0.5

du -ch "$out"/*.png | tail -1 >&2
step "pictures in $out"
