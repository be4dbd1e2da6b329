#!/usr/bin/env bash
# deploy/k10-cluster on the unhappy paths: an option without its value exits 2 at once (it used
# to spin forever), a process that dies (corrupt model at start; a client, then the server, dying
# during a run) ends the launcher at once with exit 2 and that process's last log line, and
# SIGTERM stops everything once and removes the socket folder.
source "$(dirname "$0")/cluster_lib.bash" "$1"
launcher=$(cd "$(dirname "$0")/../.." && pwd)/deploy/k10-cluster
make_model torus torus 32
unset DISPLAY

# Options without a value: exit 2 within a few seconds, naming the option.
for opt in --clients --logs --threads --tile; do
    rc=0
    K10_BIN=$BIN timeout 10 "$launcher" "$WORK/torus.k10" $opt > "$LOGS/novalue.log" 2>&1 || rc=$?
    [ "$rc" = 2 ] || fail "k10-cluster MODEL $opt exited $rc, expected 2: $(cat "$LOGS/novalue.log")"
    grep -q -- "$opt: expected a value" "$LOGS/novalue.log" || fail "$opt: no clear line: $(cat "$LOGS/novalue.log")"
done

# A corrupt model: the server and the clients refuse it at once; the launcher must not wait for
# the display's 60 s timeout, and must say which process died and why.
head -c 4096 "$WORK/torus.k10" > "$WORK/corrupt.k10"
mkdir -p "$WORK/tmp1"
rc=0
start_s=$(date +%s.%N)
TMPDIR=$WORK/tmp1 K10_BIN=$BIN timeout 30 "$launcher" "$WORK/corrupt.k10" --clients 2 \
    --size 64x64 --frames 2 --logs "$WORK/run1" > "$LOGS/corrupt.log" 2>&1 || rc=$?
took=$("$PY" -c "import time; print(round(time.time() - $start_s, 1))")
[ "$rc" = 2 ] || fail "corrupt model: k10-cluster exited $rc, expected 2: $(cat "$LOGS/corrupt.log")"
"$PY" -c "import sys; sys.exit(0 if $took < 10 else 1)" || fail "corrupt model: took $took s"
grep -q "k10-cluster: .*corrupt.k10" "$LOGS/corrupt.log" \
    || fail "corrupt model: no last log line naming the model: $(cat "$LOGS/corrupt.log")"
for p in $(cat "$WORK/run1/pids"); do kill -0 "$p" 2>/dev/null && fail "process $p survived"; done
[ -z "$(ls -A "$WORK/tmp1")" ] || fail "socket folder left behind: $(ls "$WORK/tmp1")"
note "corrupt model: exit 2 after $took s: $(tail -n 1 "$LOGS/corrupt.log")"

# A client that dies on its own during a long orbit (killed by a wrapper after 2 s): the launcher
# ends within a few seconds with exit 2, naming the client, its exit code and its last log line.
mkdir -p "$WORK/crashbin" "$WORK/tmp3"
for f in "$BIN"/*; do ln -s "$f" "$WORK/crashbin/$(basename "$f")"; done
rm "$WORK/crashbin/k10-raytracer"
printf '#!/usr/bin/env bash\nexec timeout -s KILL 2 %q "$@"\n' "$BIN/k10-raytracer" > "$WORK/crashbin/k10-raytracer"
chmod +x "$WORK/crashbin/k10-raytracer"
rc=0
start_s=$(date +%s.%N)
TMPDIR=$WORK/tmp3 K10_BIN=$WORK/crashbin timeout 60 "$launcher" "$WORK/torus.k10" --clients 2 \
    --size 64x64 --frames 100000 --logs "$WORK/run3" > "$LOGS/client-dies.log" 2>&1 || rc=$?
took=$("$PY" -c "import time; print(round(time.time() - $start_s, 1))")
[ "$rc" = 2 ] || fail "a dying client: k10-cluster exited $rc, expected 2: $(cat "$LOGS/client-dies.log")"
"$PY" -c "import sys; sys.exit(0 if $took < 15 else 1)" || fail "a dying client: took $took s"
grep -q "^k10-cluster: client [12] exited on its own (exit 137): .*k10-raytracer" "$LOGS/client-dies.log" \
    || fail "a dying client: no line naming it with its last log line: $(cat "$LOGS/client-dies.log")"
for p in $(cat "$WORK/run3/pids"); do kill -0 "$p" 2>/dev/null && fail "process $p survived"; done
[ -z "$(ls -A "$WORK/tmp3")" ] || fail "a dying client: socket folder left behind: $(ls "$WORK/tmp3")"
note "a dying client: exit 2 after $took s: $(tail -n 1 "$LOGS/client-dies.log")"

# The server killed during a run: the same, naming the server.
mkdir -p "$WORK/tmp4"
TMPDIR=$WORK/tmp4 K10_BIN=$BIN "$launcher" "$WORK/torus.k10" --clients 2 --size 64x64 \
    --frames 100000 --logs "$WORK/run4" > "$LOGS/server-dies.log" 2>&1 &
launcher_pid=$!
PIDS+=($launcher_pid)
wait_for_file "$WORK/run4/frames/frame_0001.png" 30
server=$(cut -d' ' -f1 "$WORK/run4/pids")
kill -KILL "$server"
for ((i = 0; i < 250; i++)); do kill -0 "$launcher_pid" 2>/dev/null || break; sleep 0.02; done
kill -0 "$launcher_pid" 2>/dev/null && fail "the launcher did not notice its server died"
rc=0
wait "$launcher_pid" || rc=$?
[ "$rc" = 2 ] || fail "a dead server: k10-cluster exited $rc, expected 2: $(cat "$LOGS/server-dies.log")"
grep -q "^k10-cluster: the image server exited on its own (exit 137): " "$LOGS/server-dies.log" \
    || fail "a dead server: no line naming it: $(cat "$LOGS/server-dies.log")"
for p in $(cat "$WORK/run4/pids"); do kill -0 "$p" 2>/dev/null && fail "process $p survived"; done
[ -z "$(ls -A "$WORK/tmp4")" ] || fail "a dead server: socket folder left behind: $(ls "$WORK/tmp4")"
note "a dead server: $(tail -n 1 "$LOGS/server-dies.log")"

# SIGTERM during a long orbit: "stopping" once, every process gone, the socket folder removed,
# even when a second SIGTERM arrives during the clean-up.
mkdir -p "$WORK/tmp2"
TMPDIR=$WORK/tmp2 K10_BIN=$BIN "$launcher" "$WORK/torus.k10" --clients 2 --size 128x128 \
    --frames 100000 --logs "$WORK/run2" > "$LOGS/term.log" 2>&1 &
launcher_pid=$!
PIDS+=($launcher_pid)
wait_for_file "$WORK/run2/frames/frame_0001.png" 30
kill -TERM "$launcher_pid"
sleep 0.05
kill -TERM "$launcher_pid" 2>/dev/null
for ((i = 0; i < 250; i++)); do kill -0 "$launcher_pid" 2>/dev/null || break; sleep 0.02; done
kill -0 "$launcher_pid" 2>/dev/null && fail "the launcher ignored SIGTERM"
wait "$launcher_pid"
rc=$?
[ "$rc" = 143 ] || fail "SIGTERM: exit $rc, expected 143"
[ "$(grep -c stopping "$LOGS/term.log")" = 1 ] || fail "SIGTERM: 'stopping' not printed once: $(cat "$LOGS/term.log")"
for p in $(cat "$WORK/run2/pids"); do kill -0 "$p" 2>/dev/null && fail "process $p survived SIGTERM"; done
[ -z "$(ls -A "$WORK/tmp2")" ] || fail "SIGTERM: socket folder left behind: $(ls "$WORK/tmp2")"
note "options without values, a dying server and SIGTERM all end the launcher cleanly"
