# k10-cluster --hosts FILE (sourced by deploy/k10-cluster): server and display on this machine,
# clients over OpenSSH on the hosts of FILE. Uses the launcher's variables and helpers.

# One ssh connection per host, opened by the probe and shared (ControlMaster) by the session
# that runs the host's clients and by the one that stops them: one handshake per host.
ssh_ctl=$(mktemp -d "${TMPDIR:-/tmp}/k10-ssh.XXXXXX")
ssh_opts=(-o BatchMode=yes -o ConnectTimeout=10 -o ServerAliveInterval=5
    -o ControlMaster=auto -o "ControlPath=$ssh_ctl/%C" -o ControlPersist=30)
close_masters() {
    local h
    for h in "${hosts[@]}"; do ssh "${ssh_opts[@]}" -O exit "$h" > /dev/null 2>&1; done
    rm -rf "$ssh_ctl"
}
on_stop+=(close_masters)
[ -n "$ssh_config" ] && { [ -f "$ssh_config" ] || die "--ssh-config: $ssh_config: no such file"; ssh_opts=(-F "$ssh_config" "${ssh_opts[@]}"); }
command -v ssh > /dev/null || die "--hosts: ssh not found (install openssh-client)"
[ -f "$hosts_file" ] && [ -r "$hosts_file" ] || die "--hosts: $hosts_file: no such file"
remote_bin=${remote_bin:-$bin}

# host[:clients] a line; '#' starts a comment; user@host allowed.
hosts=()
counts=()
lineno=0
while IFS= read -r line || [ -n "$line" ]; do
    lineno=$((lineno + 1))
    line=${line%%#*}
    line=$(echo "$line" | tr -d '[:space:]')
    [ -z "$line" ] && continue
    if [[ "$line" =~ ^([A-Za-z0-9_][A-Za-z0-9_.-]*@)?[A-Za-z0-9_][A-Za-z0-9_.-]*(:([0-9]+))?$ ]]; then
        n=${BASH_REMATCH[3]:-1}
        [ "$n" -ge 1 ] && [ "$n" -le 256 ] \
            || die "--hosts $hosts_file:$lineno: '$line': clients must be in 1..256"
        hosts+=("${line%%:*}")
        counts+=("$n")
    else
        die "--hosts $hosts_file:$lineno: '$line' is not host[:clients]"
    fi
done < "$hosts_file"
[ ${#hosts[@]} -ge 1 ] || die "--hosts $hosts_file: no hosts listed"

# Every host answers over ssh and has the client, before anything starts.
probe_dir=$(mktemp -d "${TMPDIR:-/tmp}/k10-probe.XXXXXX")
for i in "${!hosts[@]}"; do
    ssh "${ssh_opts[@]}" -n "${hosts[$i]}" "test -x '$remote_bin/k10-raytracer'" \
        > "$probe_dir/$i" 2>&1 &
    probe_pids[$i]=$!
done
for i in "${!hosts[@]}"; do
    wait "${probe_pids[$i]}"
    rc=$?
    h=${hosts[$i]}
    if [ "$rc" = 255 ]; then
        why=$(grep -v '^Warning: Permanently added' "$probe_dir/$i" | tail -n 1)
        rm -rf "$probe_dir"
        die "--hosts: ssh $h failed: ${why:-exit 255}"
    elif [ "$rc" != 0 ]; then
        rm -rf "$probe_dir"
        die "--hosts: $h has no $remote_bin/k10-raytracer (install K10 there or pass --remote-bin)"
    fi
done
rm -rf "$probe_dir"

# The address the hosts reach us at: our source address on the route to the first host.
if [ -z "$advertise" ]; then
    first=$(ssh "${ssh_opts[@]}" -G "${hosts[0]}" 2>/dev/null | awk '$1 == "hostname" { print $2; exit }')
    first_ip=$(getent ahostsv4 "${first:-${hosts[0]#*@}}" | awk '{ print $1; exit }')
    [ -n "$first_ip" ] && advertise=$(ip -o route get "$first_ip" 2>/dev/null | sed -n 's/.* src \([0-9.]*\).*/\1/p')
    [ -n "$advertise" ] || die "--advertise: cannot tell which address ${hosts[0]} reaches this machine at; pass --advertise ADDR"
fi

total=0
for i in "${!hosts[@]}"; do total=$((total + counts[i])); done
if [ "$curve" = 1 ]; then
    # One key pair per client; each host gets the server's public key and its clients' pairs
    # (over the ssh link, into a private folder there that is removed when they stop).
    keys_tmp=$(mktemp -d "${TMPDIR:-/tmp}/k10-keys.XXXXXX") || die "cannot create a key folder"
    rmdir "$keys_tmp"
    make_keys "$keys_tmp" "$total"
    first_client=1
    for i in "${!hosts[@]}"; do
        h=${hosts[$i]}
        files=(server.pub)
        for ((k = first_client; k < first_client + counts[i]; k++)); do files+=("clients/client$k.key"); done
        rdir=$(tar -C "$keys" -cf - "${files[@]}" | ssh "${ssh_opts[@]}" "$h" \
            'umask 077; d=$(mktemp -d "${TMPDIR:-/tmp}/k10-keys.XXXXXX") && tar -xf - -C "$d" && echo "$d"' 2> "$logs/keys-$i.log") \
            && [ -n "$rdir" ] || die "--hosts: cannot hand the keys to $h: $(tail -n 1 "$logs/keys-$i.log")"
        remote_keys[$i]=$rdir
        remote_dirs+=("$h $rdir")
        first_first[$i]=$first_client
        first_client=$((first_client + counts[i]))
    done
    start_server "tcp://*:$port" "tcp://127.0.0.1:$((port + 1))"
else
    start_server "tcp://*:$port" "tcp://127.0.0.1:$((port + 1))" --insecure
fi
for i in "${!hosts[@]}"; do
    h=${hosts[$i]}
    log="$logs/${h//[^A-Za-z0-9_.-]/_}.log"
    # One session per host starts its clients, prints their pids (stop_remote kills them on
    # their host: ending the ssh does not reach processes without a terminal) and waits; a
    # watcher per client prints K10GONE PID when it has ended (plain sh: no wait -n needed), so
    # the launcher sees a remote client that dies on its own.
    client="'$remote_bin/k10-raytracer' --server 'tcp://$advertise:$port' --threads $threads"
    if [ "$curve" = 1 ]; then
        d=${remote_keys[$i]}
        client+=" --key '$d'/clients/client\$((i + ${first_first[$i]} - 1)).key --server-key '$d/server.pub'"
        cleanup="; rm -rf '$d'"
    else
        client+=" --insecure"
        cleanup=""
    fi
    ssh "${ssh_opts[@]}" -n "$h" \
        "p=; for i in \$(seq 1 ${counts[$i]}); do $client & p=\"\$p \$!\"; done; echo K10PID\$p; for q in \$p; do (while kill -0 \$q 2>/dev/null; do sleep 0.3; done; echo K10GONE \$q) & done; trap 'kill -TERM \$p' TERM HUP INT; wait$cleanup" \
        > "$log" 2>&1 &
    pids+=($!)
    ssh_pid[$i]=$!
    ssh_log[$i]=$log
    watch $! "the clients on $h (their ssh session)" "$log"
done
# Collect the remote pids; a host whose session dies here is reported and everything stops.
for i in "${!hosts[@]}"; do
    for _ in $(seq 1 750); do
        grep -q '^K10PID ' "${ssh_log[$i]}" 2>/dev/null && break
        kill -0 "${ssh_pid[$i]}" 2>/dev/null || break
        sleep 0.02
    done
    rpids=$(sed -n 's/^K10PID \([0-9 ]*\)$/\1/p' "${ssh_log[$i]}" | head -n 1)
    [ -n "$rpids" ] || die "--hosts: the clients on ${hosts[$i]} did not start: $(tail -n 1 "${ssh_log[$i]}")"
    for r in $rpids; do remote_stop+=("${hosts[$i]} $r"); done
done
echo "${pids[*]}" > "$logs/pids"
hosts_watch() {
    local i line
    for i in "${!hosts[@]}"; do
        grep -q '^K10GONE ' "${ssh_log[$i]}" 2>/dev/null || continue
        line=$(grep -v -e '^K10PID ' -e '^K10GONE ' -e '^[[:space:]]*$' "${ssh_log[$i]}" | tail -n 1)
        die "--hosts: a client on ${hosts[$i]} ended on its own: ${line:-its log is empty} (see ${ssh_log[$i]})"
    done
}
watch_hook=hosts_watch
echo "k10-cluster: server on tcp://$advertise:$port, $total clients on ${#hosts[@]} hosts, logs in $logs" >&2
run_display "tcp://127.0.0.1:$((port + 1))"
exit $?
