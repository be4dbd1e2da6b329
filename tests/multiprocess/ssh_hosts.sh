#!/usr/bin/env bash
# deploy/k10-cluster --hosts: two "remote hosts" are network namespaces running their own sshd
# (a test-only config, key login only, host and client keys generated here), the launcher runs
# in a third ("the workstation") with the server and display. The first run is encrypted with
# the CURVE keys the launcher makes and hands out itself (no key typed, nothing left behind on
# the hosts), the second --insecure. Frames identical to k10-render,
# the time from the command to the first complete frame reported, every remote client gone
# after the launcher ends (also after a SIGTERM in the middle); then the bad inputs: a --hosts
# line that does not parse, an unknown host, a host that refuses ssh, each one line and exit 2
# with nothing left running.
# Daemons, ssh handshakes and several launches: up to a few minutes on a loaded 2-core machine.
export K10_TEST_TIMEOUT=${K10_TEST_TIMEOUT:-280}
source "$(dirname "$0")/cluster_lib.bash" "$1"
source "$(dirname "$0")/netns_lib.bash"
netns_require
SSHD=$(command -v sshd || echo /usr/sbin/sshd)
[ -x "$SSHD" ] || skip "sshd is missing (deploy/setup.sh installs openssh-server)"
command -v ssh-keygen > /dev/null || skip "ssh-keygen is missing"
LAUNCHER=$(cd "$(dirname "$0")/../.." && pwd)/deploy/k10-cluster
make_model torus torus 48

netns_bridge
netns_host ws 10
netns_host h1 11
netns_host h2 12
netns_host h3 13 # up, but no sshd: refuses connections

S=$WORK/ssh
mkdir -p "$S"
chmod 700 "$S"
ssh-keygen -q -t ed25519 -N '' -f "$S/host_key" || fail "ssh-keygen (host key) failed"
ssh-keygen -q -t ed25519 -N '' -f "$S/client_key" || fail "ssh-keygen (client key) failed"
cp "$S/client_key.pub" "$S/authorized_keys"
mkdir -p /run/sshd # sshd's privilege separation folder (Debian makes it at service start)
for h in h1 h2; do
    cat > "$S/sshd_$h.conf" << CONF
ListenAddress $(netns_ip $h):2222
HostKey $S/host_key
AuthorizedKeysFile $S/authorized_keys
PermitRootLogin prohibit-password
PubkeyAuthentication yes
PasswordAuthentication no
KbdInteractiveAuthentication no
UsePAM no
StrictModes no
PidFile $S/sshd_$h.pid
CONF
    start "sshd-$h" $(on_host "$h") "$SSHD" -D -e -f "$S/sshd_$h.conf"
    echo "[$(netns_ip $h)]:2222 $(cut -d' ' -f1,2 "$S/host_key.pub")" >> "$S/known_hosts"
done
cat > "$S/config" << CONF
Host h1
    HostName $(netns_ip h1)
Host h2
    HostName $(netns_ip h2)
Host h3
    HostName $(netns_ip h3)
Host *
    Port 2222
    User root
    IdentityFile $S/client_key
    IdentitiesOnly yes
    UserKnownHostsFile $S/known_hosts
    StrictHostKeyChecking yes
    LogLevel ERROR
CONF
for h in h1 h2; do
    for ((i = 0; i < 250; i++)); do
        in_host ws ssh -F "$S/config" -o BatchMode=yes -n $h true 2> /dev/null && break
        sleep 0.02
    done
    in_host ws ssh -F "$S/config" -o BatchMode=yes -n $h true 2> "$LOGS/ssh-probe.log" \
        || fail "sshd on $h does not answer: $(tail -n 1 "$LOGS/ssh-probe.log")"
done
note "sshd runs on h1 and h2"

# remote_clients: k10-raytracer processes running in the remote hosts' namespaces.
remote_clients() {
    local h p n=0
    for h in h1 h2 h3; do
        for p in $(ip netns pids "$(netns_name $h)" 2> /dev/null); do
            [ "$(cat /proc/$p/comm 2> /dev/null)" = k10-raytracer ] && n=$((n + 1))
        done
    done
    echo $n
}

# key_dirs: the key folders the launcher made here or on the hosts (one /tmp: namespaces share it).
key_dirs() { ls -d "${TMPDIR:-/tmp}"/k10-keys.* 2> /dev/null | wc -l; }
keys_before=$(key_dirs)
printf '# two hosts\nh1:2   # two clients\n\nh2\n' > "$WORK/hosts"
t0=$(date +%s.%N)
in_host ws "$LAUNCHER" "$WORK/torus.k10" --hosts "$WORK/hosts" --ssh-config "$S/config" \
    --remote-bin "$BIN" --headless --frames 4 --size 256x256 --out "$WORK/out" \
    --logs "$WORK/cluster-logs" > "$LOGS/launcher.log" 2>&1 \
    || fail "k10-cluster --hosts failed: $(tail -n 3 "$LOGS/launcher.log")"
t1=$(date +%s.%N)
grep 'first complete frame' "$LOGS/launcher.log" | sed "s/^/$TEST_NAME: ssh launch: /"
note "ssh launch: the whole run of 4 frames took $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }') s"
[ "$(grep -c ' joined ' "$WORK/cluster-logs/server.log")" = 3 ] || fail "expected 3 remote clients to join"
grep -q 'CURVE on: 3 client keys, 1 display keys' "$WORK/cluster-logs/server.log" \
    || fail "the --hosts run was not encrypted: $(grep -m1 -e CURVE -e insecure "$WORK/cluster-logs/server.log")"
! grep -q 'neither encrypted' "$WORK/cluster-logs/server.log" || fail "a keyed run warned about plain traffic"
[ "$(key_dirs)" = "$keys_before" ] || fail "the launcher left key folders behind: $(ls -d "${TMPDIR:-/tmp}"/k10-keys.*)"
[ "$(json_get "$WORK/out/frames.json" 'max(f["clients"] for f in d["frames"])')" -ge 2 ] \
    || fail "the remote clients did not share the frames"
ls "$WORK/cluster-logs"/h1.log "$WORK/cluster-logs"/h2.log > /dev/null || fail "per-host logs are missing"
check_identical "$WORK/torus.k10" "$WORK/out"
sleep 0.5
[ "$(remote_clients)" = 0 ] || fail "$(remote_clients) remote clients still run after the launcher ended"

# SIGTERM in the middle (the window case: the display runs until it is stopped).
$(on_host ws) "$LAUNCHER" "$WORK/torus.k10" --hosts "$WORK/hosts" --insecure --ssh-config "$S/config" \
    --remote-bin "$BIN" --headless --frames 100000 --size 64x64 --out "$WORK/out-term" \
    --logs "$WORK/term-logs" > "$LOGS/launcher-term.log" 2>&1 &
launcher=$!
PIDS+=($launcher)
wait_for_file "$WORK/out-term/frame_0002.png" 30
[ "$(remote_clients)" = 3 ] || fail "expected 3 remote clients while running, saw $(remote_clients)"
kill -TERM "$launcher"
wait "$launcher"
for ((i = 0; i < 150; i++)); do [ "$(remote_clients)" = 0 ] && break; sleep 0.02; done
[ "$(remote_clients)" = 0 ] || fail "$(remote_clients) remote clients survived the launcher's SIGTERM"
note "SIGTERM to the launcher stopped every remote client"

# A remote client that dies on its own (kill -9 on its host) ends the launcher: exit 2, one line
# naming the host, every other remote client stopped.
$(on_host ws) "$LAUNCHER" "$WORK/torus.k10" --hosts "$WORK/hosts" --ssh-config "$S/config" \
    --remote-bin "$BIN" --headless --frames 100000 --size 64x64 --out "$WORK/out-kill" \
    --logs "$WORK/kill-logs" > "$LOGS/launcher-kill.log" 2>&1 &
launcher=$!
PIDS+=($launcher)
wait_for_file "$WORK/out-kill/frame_0002.png" 30
victim=""
for p in $(ip netns pids "$(netns_name h2)" 2> /dev/null); do
    [ "$(cat /proc/$p/comm 2> /dev/null)" = k10-raytracer ] && victim=$p
done
[ -n "$victim" ] || fail "no remote client on h2 to kill"
kill -KILL "$victim"
for ((i = 0; i < 500; i++)); do kill -0 "$launcher" 2>/dev/null || break; sleep 0.02; done
kill -0 "$launcher" 2>/dev/null && fail "the launcher did not notice a remote client died"
rc=0
wait "$launcher" || rc=$?
[ "$rc" = 2 ] && grep -q "^k10-cluster: --hosts: a client on h2 ended on its own" "$LOGS/launcher-kill.log" \
    || fail "a dead remote client: exit $rc: $(cat "$LOGS/launcher-kill.log")"
for ((i = 0; i < 150; i++)); do [ "$(remote_clients)" = 0 ] && break; sleep 0.02; done
[ "$(remote_clients)" = 0 ] || fail "$(remote_clients) remote clients survived after one died"
note "a dead remote client: $(tail -n 1 "$LOGS/launcher-kill.log")"

# bad_hosts NAME EXPECTED-TEXT: the launcher with hosts file NAME exits 2 with one line naming it.
bad_hosts() {
    local rc=0
    in_host ws "$LAUNCHER" "$WORK/torus.k10" --hosts "$WORK/$1" --ssh-config "$S/config" \
        --remote-bin "$BIN" --headless --frames 1 --size 64x64 --out "$WORK/out-$1" \
        --logs "$WORK/logs-$1" > "$LOGS/bad-$1.log" 2>&1 || rc=$?
    [ "$rc" = 2 ] || fail "--hosts $1: exit $rc, expected 2: $(cat "$LOGS/bad-$1.log")"
    [ "$(wc -l < "$LOGS/bad-$1.log")" = 1 ] || fail "--hosts $1: not one line: $(cat "$LOGS/bad-$1.log")"
    grep -q -- "$2" "$LOGS/bad-$1.log" || fail "--hosts $1: '$2' not in: $(cat "$LOGS/bad-$1.log")"
    [ "$(remote_clients)" = 0 ] || fail "--hosts $1: remote clients left running"
    [ ! -e "$WORK/logs-$1/server.log" ] || fail "--hosts $1: the server was started"
    note "--hosts $1: $(cat "$LOGS/bad-$1.log")"
}
printf 'h1\nh1:two\n' > "$WORK/syntax"
bad_hosts syntax "syntax:2: 'h1:two' is not host\[:clients\]"
printf 'h1\nno-such-host.invalid\n' > "$WORK/unknown"
bad_hosts unknown "ssh no-such-host.invalid failed: .*no-such-host.invalid"
printf 'h1\nh3:2\n' > "$WORK/refuses"
bad_hosts refuses "ssh h3 failed: .*refused"
# A remote host that takes the connection but refuses the key.
ssh-keygen -q -t ed25519 -N '' -f "$S/other_key"
sed "s|IdentityFile $S/client_key|IdentityFile $S/other_key|" "$S/config" > "$S/config-badkey"
printf 'h2\n' > "$WORK/badkey"
rc=0
in_host ws "$LAUNCHER" "$WORK/torus.k10" --hosts "$WORK/badkey" --insecure --ssh-config "$S/config-badkey" \
    --remote-bin "$BIN" --headless --frames 1 --out "$WORK/out-badkey" --logs "$WORK/logs-badkey" \
    > "$LOGS/bad-badkey.log" 2>&1 || rc=$?
[ "$rc" = 2 ] && grep -q "ssh h2 failed: .*Permission denied" "$LOGS/bad-badkey.log" \
    || fail "a refused key: exit $rc: $(cat "$LOGS/bad-badkey.log")"
note "refused key: $(cat "$LOGS/bad-badkey.log")"
# --curve with --insecure is refused before anything starts.
rc=0
"$LAUNCHER" "$WORK/torus.k10" --hosts "$WORK/hosts" --curve --insecure --logs "$WORK/logs-both" \
    > "$LOGS/bad-both.log" 2>&1 || rc=$?
[ "$rc" = 2 ] && grep -q -- "--curve and --insecure" "$LOGS/bad-both.log" || fail "--curve --insecure: exit $rc"
[ "$(key_dirs)" = "$keys_before" ] || fail "key folders left behind after the failed launches"
