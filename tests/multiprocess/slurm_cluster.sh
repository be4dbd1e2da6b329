#!/usr/bin/env bash
# deploy/k10-cluster --slurm against a real single-host Slurm that this test starts itself
# (Debian's slurm-wlm and munge): its own munge key and run folder (owned by munge), a generated
# slurm.conf with one node (this host), proctrack/linuxproc, task/none, state, spool and logs in
# a temporary folder, unusual ports. The job runs the server on the batch host and one srun step
# of 2 clients that fetch the model; the display connects from "the workstation" to the endpoint
# the job prints, then runs headless inside the job. Frames identical to k10-render, the time
# from the command to the first complete frame reported, the job cancelled and nothing left
# running; a Slurm that does not answer is one line and exit 2. Skips (77) only where Slurm
# cannot be started.
# Daemons, ssh handshakes and several launches: up to a few minutes on a loaded 2-core machine.
export K10_TEST_TIMEOUT=${K10_TEST_TIMEOUT:-280}
source "$(dirname "$0")/cluster_lib.bash" "$1"
[ "$(id -u)" = 0 ] || skip "starting slurmctld/slurmd/munged needs root"
for tool in slurmctld slurmd munged munge sbatch salloc srun scancel squeue sinfo scontrol runuser; do
    command -v "$tool" > /dev/null || [ -x "/usr/sbin/$tool" ] \
        || skip "$tool is missing (deploy/setup.sh installs slurm-wlm and munge)"
done
id munge > /dev/null 2>&1 || skip "there is no munge user (install munge)"
LAUNCHER=$(cd "$(dirname "$0")/../.." && pwd)/deploy/k10-cluster
make_model torus torus 48

# The munge user must reach its folders: a world-readable folder apart from $WORK.
SD=$(mktemp -d /tmp/k10-slurm.XXXXXX)
chmod 755 "$SD"
NODE=$(hostname -s)
BASE=$((30000 + $$ % 10000 * 3))
K10_PORT=$((BASE + 2)) # the job's server: clients on BASE+2, display on BASE+3
CTLD_PID="" SLURMD_PID=""
export SLURM_CONF=$SD/slurm.conf

# k10_leftovers: processes of this test's cluster (the job's server and clients).
k10_leftovers() {
    local p cmd n=0
    for p in /proc/[0-9]*; do
        cmd=$({ tr '\0' ' ' < "$p/cmdline"; } 2> /dev/null) || continue # (gone meanwhile)
        case "$cmd" in
        *k10-image-server*"$WORK"* | *k10-raytracer*":$K10_PORT"* | *k10-display*":$((K10_PORT + 1))"*) n=$((n + 1)) ;;
        esac
    done
    echo $n
}

slurm_teardown() {
    local i p
    if [ -n "$CTLD_PID" ] && kill -0 "$CTLD_PID" 2> /dev/null; then
        # Jobs first, while slurmd can still end their steps; then the daemons.
        scancel --full --quiet "--user=$(id -un)" 2> /dev/null
        for ((i = 0; i < 100; i++)); do
            [ -z "$(squeue -h 2> /dev/null)" ] && break
            sleep 0.1
        done
    fi
    for p in $SLURMD_PID $CTLD_PID; do kill -TERM "$p" 2> /dev/null; done
    for ((i = 0; i < 50; i++)); do
        kill -0 $SLURMD_PID $CTLD_PID 2> /dev/null || break
        sleep 0.1
    done
    for p in $SLURMD_PID $CTLD_PID; do kill -KILL "$p" 2> /dev/null; done
    [ -f "$SD/munge/run/munged.pid" ] && kill -TERM "$(cat "$SD/munge/run/munged.pid")" 2> /dev/null
    wait 2> /dev/null
    [ -n "${K10_KEEP:-}" ] || rm -rf "$SD"
}
CLEANUP_HOOKS+=(slurm_teardown)

# munge: a key of its own and a run folder owned by the munge user.
mkdir -p "$SD/munge/run" "$SD/munge/lib" "$SD/munge/log" "$SD/state" "$SD/spool" "$SD/log"
dd if=/dev/urandom of="$SD/munge/munge.key" bs=1024 count=1 status=none
chown -R munge:munge "$SD/munge"
chmod 700 "$SD/munge/lib" "$SD/munge/log"
chmod 600 "$SD/munge/munge.key"
SOCK=$SD/munge/run/munge.socket
runuser -u munge -- "$(command -v munged || echo /usr/sbin/munged)" --key-file="$SD/munge/munge.key" \
    --socket="$SOCK" --pid-file="$SD/munge/run/munged.pid" --log-file="$SD/munge/log/munged.log" \
    --seed-file="$SD/munge/lib/munged.seed" > "$LOGS/munged.log" 2>&1 \
    || skip "munged would not start: $(tail -n 1 "$LOGS/munged.log")"
munge -n -S "$SOCK" | unmunge -S "$SOCK" > /dev/null 2>&1 || skip "munge does not work here"

cat > "$SLURM_CONF" << CONF
ClusterName=k10test
SlurmctldHost=$NODE
SlurmctldPort=$BASE
SlurmdPort=$((BASE + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$SOCK
CredType=cred/munge
StateSaveLocation=$SD/state
SlurmdSpoolDir=$SD/spool
SlurmctldPidFile=$SD/slurmctld.pid
SlurmdPidFile=$SD/slurmd.pid
SlurmctldLogFile=$SD/log/slurmctld.log
SlurmdLogFile=$SD/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
InactiveLimit=0
KillWait=2
MessageTimeout=5
NodeName=$NODE CPUs=$(nproc) State=UNKNOWN
PartitionName=k10 Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
"$(command -v slurmctld || echo /usr/sbin/slurmctld)" -D -f "$SLURM_CONF" > "$LOGS/slurmctld.log" 2>&1 &
CTLD_PID=$!
"$(command -v slurmd || echo /usr/sbin/slurmd)" -D -f "$SLURM_CONF" -N "$NODE" > "$LOGS/slurmd.log" 2>&1 &
SLURMD_PID=$!
for ((i = 0; i < 150; i++)); do
    [ "$(sinfo -h -o %t 2> /dev/null)" = idle ] && break
    kill -0 "$CTLD_PID" 2> /dev/null && kill -0 "$SLURMD_PID" 2> /dev/null || break
    sleep 0.1
done
[ "$(sinfo -h -o %t 2> /dev/null)" = idle ] \
    || skip "Slurm did not start here: $(tail -n 1 "$LOGS/slurmctld.log" "$SD/log/slurmctld.log" "$SD/log/slurmd.log" 2> /dev/null | grep -v '^==' | tail -n 1)"
note "single-host Slurm up (node $NODE, slurmctld port $BASE)"

# 1. Submitted with sbatch; the display here connects to the endpoint the job prints.
t0=$(date +%s.%N)
"$LAUNCHER" "$WORK/torus.k10" --slurm --clients 2 --threads 1 --port "$K10_PORT" \
    --headless --frames 4 --size 256x256 --out "$WORK/out" --logs "$WORK/run1" \
    > "$LOGS/launcher.log" 2>&1 || fail "k10-cluster --slurm failed: $(tail -n 3 "$LOGS/launcher.log")"
grep 'first complete frame' "$LOGS/launcher.log" | sed "s/^/$TEST_NAME: slurm launch: /"
note "slurm launch: 4 frames in $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }') s"
job=$(sed -n 's/^k10-cluster: submitted Slurm job \([0-9]*\)$/\1/p' "$LOGS/launcher.log")
[ -n "$job" ] || fail "the launcher did not submit a job"
grep -q "cancelled Slurm job $job" "$LOGS/launcher.log" || fail "the launcher did not cancel job $job"
job_out=$WORK/run1/slurm-$job.out
grep -q '^k10: 2 clients of 1 threads started' "$job_out" || fail "the job did not start its clients"
# Encrypted with the keys the launcher made (no key typed), and they are gone afterwards.
grep -q 'CURVE on: 2 client keys, 1 display keys' "$job_out" || fail "the Slurm run was not encrypted"
! grep -q -e 'neither encrypted' -e 'insecure' "$job_out" "$WORK/run1/display.log" \
    || fail "the keyed Slurm run warned about plain traffic"
[ ! -e "$WORK/run1/keys" ] || fail "the launcher left its keys in $WORK/run1/keys"
[ "$(json_get "$WORK/out/frames.json" 'max(f["clients"] for f in d["frames"])')" = 2 ] \
    || fail "not both srun tasks rendered"
check_identical "$WORK/torus.k10" "$WORK/out"
for ((i = 0; i < 100; i++)); do
    [ -z "$(squeue -h)" ] && [ "$(k10_leftovers)" = 0 ] && break
    sleep 0.1
done
[ -z "$(squeue -h)" ] || fail "jobs left in the queue: $(squeue -h)"
[ "$(k10_leftovers)" = 0 ] || fail "$(k10_leftovers) K10 processes left running after scancel"
note "job $job cancelled, nothing left running"

# 2. The display headless inside the job; the job ends by itself.
"$LAUNCHER" "$WORK/torus.k10" --slurm --clients 2 --port "$K10_PORT" --display-in-job \
    --headless --frames 3 --size 192x192 --out "$WORK/out2" --logs "$WORK/run2" \
    > "$LOGS/launcher2.log" 2>&1 || fail "k10-cluster --slurm --display-in-job failed: $(tail -n 3 "$LOGS/launcher2.log")"
grep 'first complete frame' "$LOGS/launcher2.log" | sed "s/^/$TEST_NAME: slurm launch, display in the job: /"
check_identical "$WORK/torus.k10" "$WORK/out2"
for ((i = 0; i < 100; i++)); do [ -z "$(squeue -h)" ] && [ "$(k10_leftovers)" = 0 ] && break; sleep 0.1; done
[ -z "$(squeue -h)" ] && [ "$(k10_leftovers)" = 0 ] || fail "the headless job left something running"

# 3. Inside an existing allocation (salloc runs the launcher with SLURM_JOB_ID set): the recipe
#    runs at once in it, no second job is submitted. Unencrypted (--insecure) this time.
salloc --ntasks=2 --cpus-per-task=1 "$LAUNCHER" "$WORK/torus.k10" --slurm --insecure \
    --port "$K10_PORT" --display-in-job --headless --frames 2 --size 128x128 --out "$WORK/out3" \
    --logs "$WORK/run-alloc" > "$LOGS/launcher-alloc.log" 2>&1 \
    || fail "k10-cluster --slurm inside salloc failed: $(tail -n 3 "$LOGS/launcher-alloc.log")"
grep -q 'inside Slurm job [0-9]*: running the recipe here' "$LOGS/launcher-alloc.log" \
    || fail "the launcher did not see the allocation"
grep -q 'submitted Slurm job' "$LOGS/launcher-alloc.log" && fail "a job was submitted inside the allocation"
check_identical "$WORK/torus.k10" "$WORK/out3"
for ((i = 0; i < 100; i++)); do [ -z "$(squeue -h)" ] && [ "$(k10_leftovers)" = 0 ] && break; sleep 0.1; done
[ -z "$(squeue -h)" ] && [ "$(k10_leftovers)" = 0 ] || fail "the allocation left something running"
note "inside an allocation: frames identical, nothing left running"

# 4. A Slurm that is not there: one line, exit 2, nothing submitted or started.
sed "s/^SlurmctldPort=.*/SlurmctldPort=$((BASE + 5))/" "$SLURM_CONF" > "$SD/dead.conf"
rc=0
SLURM_CONF=$SD/dead.conf "$LAUNCHER" "$WORK/torus.k10" --slurm --clients 2 \
    --headless --frames 1 --logs "$WORK/run3" > "$LOGS/launcher3.log" 2>&1 || rc=$?
[ "$rc" = 2 ] && [ "$(wc -l < "$LOGS/launcher3.log")" = 1 ] \
    && grep -q -- "--slurm: no Slurm controller answers" "$LOGS/launcher3.log" \
    || fail "a dead Slurm: exit $rc: $(cat "$LOGS/launcher3.log")"
note "no Slurm: $(cat "$LOGS/launcher3.log")"
[ "$(k10_leftovers)" = 0 ] || fail "K10 processes left after the refused launch"
