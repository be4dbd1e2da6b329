# Shared by the multi-process tests (sourced, not a test itself): start K10 processes on this
# machine, remember them, and kill every one of them when the script ends, whatever happens.
# Usage: source cluster_lib.bash BIN_DIR
set -u
BIN=$(cd "$1" && pwd)
WORK=$(mktemp -d "${TMPDIR:-/tmp}/k10-mp.XXXXXX")
PIDS=()
LOGS=$WORK/logs
# Clients without --model cache what they fetch: inside the test, never in the real home.
export XDG_CACHE_HOME=$WORK/xdg-cache
mkdir -p "$LOGS"
TEST_NAME=$(basename "$0" .sh)

# Scripts add their own teardown (network namespaces, Slurm daemons, ...) to CLEANUP_HOOKS; they
# run after every recorded process is gone, in reverse order, also on failure.
CLEANUP_HOOKS=()
cleanup() {
    local rc=$? hook_i
    for p in "${PIDS[@]}"; do kill -TERM "$p" 2>/dev/null; done
    sleep 0.2
    for p in "${PIDS[@]}"; do kill -KILL "$p" 2>/dev/null; done
    wait "${PIDS[@]}" 2>/dev/null # (not a bare wait: daemons the hooks stop are children too)
    for ((hook_i = ${#CLEANUP_HOOKS[@]} - 1; hook_i >= 0; hook_i--)); do "${CLEANUP_HOOKS[$hook_i]}"; done
    if [ "$rc" -ne 0 ] && [ "$rc" -ne 77 ]; then # 77: skipped
        echo "---- $TEST_NAME failed (rc $rc); logs:"
        for f in "$LOGS"/*.log; do echo "== $f"; tail -n 25 "$f"; done
    fi
    [ -n "${K10_KEEP:-}" ] || rm -rf "$WORK"
    exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT TERM
# A hard bound on the whole script, whatever hangs.
# (`wait` is interruptible, so killing the watchdog also ends its sleep at once.)
(
    sleep "${K10_TEST_TIMEOUT:-150}" &
    s=$!
    trap 'kill $s 2>/dev/null; exit 0' TERM
    wait $s && echo "$TEST_NAME: timed out" >&2 && kill -TERM $$
) 2>/dev/null &
PIDS+=($!)

fail() { echo "$TEST_NAME: FAIL: $*" >&2; exit 1; }
# skip REASON: ctest reports the test as skipped (SKIP_RETURN_CODE 77 in tests/CMakeLists.txt).
skip() { echo "$TEST_NAME: SKIP: $*"; exit 77; }
note() { echo "$TEST_NAME: $*"; }

for tool in k10-image-server k10-raytracer k10-display k10-render; do
    [ -x "$BIN/$tool" ] || fail "$BIN/$tool is not built"
done
command -v compare > /dev/null || fail "ImageMagick's compare is missing (deploy/setup.sh installs it)"
PREPROCESS=${K10_PREPROCESS:-$BIN/k10-preprocess}
[ -x "$PREPROCESS" ] || fail "$PREPROCESS is not built"

CLIENTS_EP=ipc://$WORK/clients.sock
DISPLAY_EP=ipc://$WORK/display.sock
# free_tcp_port: a port on 127.0.0.1 that nothing listens on right now.
free_tcp_port() {
    "$PY" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}
# use_tcp: the server's endpoints become tcp on 127.0.0.1 (free ports) instead of ipc.
use_tcp() {
    CLIENTS_EP=tcp://127.0.0.1:$(free_tcp_port)
    DISPLAY_EP=tcp://127.0.0.1:$(free_tcp_port)
}

# make_model NAME SHAPE [RESOLUTION]: builds $WORK/NAME.k10 from synth:SHAPE.
make_model() {
    "$PREPROCESS" build "synth:$2" --resolution "${3:-48}" -o "$WORK/$1.k10" --quiet \
        > "$LOGS/preprocess-$1.log" 2>&1 || fail "k10-preprocess build synth:$2 failed"
}

# start NAME CMD ARGS...: runs a process in the background with its log in $LOGS/NAME.log.
start() {
    local name=$1
    shift
    "$@" > "$LOGS/$name.log" 2>&1 &
    PIDS+=($!)
    LAST_PID=$!
}

start_server() { start server "$BIN/k10-image-server" --clients "$CLIENTS_EP" --display "$DISPLAY_EP" "$@"; SERVER_PID=$LAST_PID; }
start_client() { local n=$1; shift; start "client$n" "$BIN/k10-raytracer" --server "$CLIENTS_EP" "$@"; }

# wait_for_file PATH SECONDS
wait_for_file() {
    local i
    for ((i = 0; i < $2 * 50; i++)); do
        [ -e "$1" ] && return 0
        sleep 0.02
    done
    fail "$1 did not appear within $2 s"
}

# wait_for_log NAME PATTERN SECONDS
wait_for_log() {
    local i
    for ((i = 0; i < $3 * 50; i++)); do
        grep -q -- "$2" "$LOGS/$1.log" 2>/dev/null && return 0
        sleep 0.02
    done
    fail "'$2' did not appear in $1.log within $3 s"
}

# wait_for_clients N: until the server has logged N client joins (frames can finish before a
# late client gets a tile, so tests that need every client wait for them first).
wait_for_clients() {
    local i
    for ((i = 0; i < 500; i++)); do
        [ "$(grep -c ' joined ' "$LOGS/server.log" 2>/dev/null)" -ge "$1" ] && return 0
        sleep 0.02
    done
    fail "the $1 clients did not join within 10 s"
}

# headless OUTDIR ARGS...: the display in headless mode (foreground, bounded).
headless() {
    local out=$1
    shift
    timeout 120 "$BIN/k10-display" --server "$DISPLAY_EP" --headless --out "$out" "$@" \
        > "$LOGS/display.log" 2>&1 || fail "k10-display --headless failed (rc $?)"
}

# json_get FILE PYTHON-EXPRESSION-ON-d
# (The system interpreter first: version-manager shims can cost seconds per call.)
PY=python3
[ -x /usr/bin/python3 ] && PY=/usr/bin/python3
json_get() { "$PY" -c "import json,sys; d=json.load(open(sys.argv[1])); print($2)" "$1"; }

# check_identical MODEL OUTDIR [K10-RENDER ARGS...]: every frame of OUTDIR/frames.json equals
# k10-render's image of the same view, level, mode, size and samples (and the extra arguments,
# e.g. the look), pixel for pixel.
check_identical() {
    local model=$1 out=$2 n=0 file ae
    shift 2
    local extra=("$@")
    local specs
    specs=$("$PY" - "$out/frames.json" <<'PYEOF'
import json, sys
for f in json.load(open(sys.argv[1]))["frames"]:
    view = ",".join(repr(float(v)) for v in f["view"])
    print(f["file"], "--view", view, "--up", f.get("up", "z"), "--level", f["level"], "--mode", f["mode"],
          "--size", "%dx%d" % tuple(f["size"]), "--samples", f.get("samples", 1))
PYEOF
) || fail "cannot read $out/frames.json"
    while read -r file args; do
        [ -n "$file" ] || continue
        "$BIN/k10-render" "$model" $args "${extra[@]}" --out "$WORK/ref_$n.png" \
            > "$LOGS/render.log" 2>&1 || fail "k10-render $args ${extra[*]} failed"
        ae=$(compare -metric AE "$out/$file" "$WORK/ref_$n.png" null: 2>&1)
        [ "$ae" = "0" ] || fail "$file differs from k10-render $args ${extra[*]} in $ae pixels"
        n=$((n + 1))
    done <<< "$specs"
    [ "$n" -ge 1 ] || fail "no frames in $out/frames.json"
    note "$n frames identical to k10-render"
}
