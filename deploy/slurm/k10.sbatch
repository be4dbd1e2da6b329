#!/usr/bin/env bash
#SBATCH --job-name=k10
#SBATCH --ntasks=2
#SBATCH --cpus-per-task=1
# deploy/slurm/k10.sbatch: a K10 render cluster as one Slurm job. The image server runs on the
# batch host, one srun step runs the job's tasks as k10-raytracer clients (SLURM_CPUS_PER_TASK
# threads each, no --model: they fetch it from the server), and either a display connects from
# the user's workstation to the endpoint printed below, or the display runs headless in the job.
#   sbatch --ntasks=8 --cpus-per-task=4 --export=ALL,K10_MODEL=$PWD/bunny.k10 deploy/slurm/k10.sbatch
#   k10-display --server tcp://BATCH-HOST:5600 --insecure        # on the workstation
# (deploy/k10-cluster --slurm does all of this with CURVE keys it makes itself.)
# Environment (sbatch --export):
#   K10_MODEL    the model file, readable on the batch host (required)
#   K10_BIN      the K10 binaries, same path on every node (default: build/bin of the submit dir)
#   K10_PORT     clients connect to PORT, the display to PORT+1 (default 5599)
#   K10_TILE     tile side (default 32)
#   K10_DISPLAY  remote (default: serve until cancelled) or headless: render K10_FRAMES (8) views
#                of K10_SIZE (512x512) into K10_OUT (default k10-frames-JOBID), then end the job
#   K10_KEYS     CURVE keys as deploy/k10-cluster makes them: server.key, server.pub, clients/
#                (clientN.key for task N-1) and displays/ (the allowlists); on a file system
#                every node shares. Without it the links are not encrypted (--insecure): use
#                that inside a trusted cluster network only.
set -u
say() { echo "k10: $*"; }
bin=${K10_BIN:-${SLURM_SUBMIT_DIR:-.}/build/bin}
port=${K10_PORT:-5599}
mode=${K10_DISPLAY:-remote}
threads=${SLURM_CPUS_PER_TASK:-1}
[ -n "${K10_MODEL:-}" ] && [ -r "$K10_MODEL" ] || { say "K10_MODEL: '${K10_MODEL:-}' is not a readable model file"; exit 2; }
for tool in k10-image-server k10-raytracer k10-display; do
    [ -x "$bin/$tool" ] || { say "K10_BIN: $bin/$tool not found"; exit 2; }
done
keys=${K10_KEYS:-}
if [ -n "$keys" ]; then
    [ -r "$keys/server.key" ] && [ -d "$keys/clients" ] && [ -d "$keys/displays" ] \
        || { say "K10_KEYS: $keys has no server.key, clients/ and displays/"; exit 2; }
    server_security=(--key "$keys/server.key" --client-keys "$keys/clients" --display-keys "$keys/displays")
    display_security=(--key "$keys/displays/display.key" --server-key "$keys/server.pub")
else
    server_security=(--insecure)
    display_security=(--insecure)
fi
case "$mode" in remote | headless) ;; *) say "K10_DISPLAY: expected remote or headless, not '$mode'"; exit 2 ;; esac
host=$(hostname)

pids=()
finish() {
    for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done
    wait 2>/dev/null
}
# k10-raytracer with the key of this task (SLURM_PROCID), run by srun on the task's node.
run_client() {
    if [ -n "$keys" ]; then
        exec "$bin/k10-raytracer" "$@" --key "$keys/clients/client$((SLURM_PROCID + 1)).key" \
            --server-key "$keys/server.pub"
    fi
    exec "$bin/k10-raytracer" "$@" --insecure
}
trap finish EXIT
trap 'say "stopping"; exit 143' TERM INT

"$bin/k10-image-server" --clients "tcp://*:$port" --display "tcp://*:$((port + 1))" "${server_security[@]}" \
    --model "$K10_MODEL" --tile "${K10_TILE:-32}" &
server=$!
pids+=($server)
sleep 0.3
kill -0 "$server" 2>/dev/null || { wait "$server"; say "the image server did not start"; exit 2; }
say "clients endpoint tcp://$host:$port"
say "display endpoint tcp://$host:$((port + 1))"

export -f run_client
export bin keys
srun --ntasks="${SLURM_NTASKS:-1}" --cpus-per-task="$threads" --label --kill-on-bad-exit=0 \
    bash -c 'run_client "$@"' k10-client --server "tcp://$host:$port" --threads "$threads" &
pids+=($!)
say "${SLURM_NTASKS:-1} clients of $threads threads started"

if [ "$mode" = headless ]; then
    out=${K10_OUT:-k10-frames-${SLURM_JOB_ID:-0}}
    "$bin/k10-display" --server "tcp://127.0.0.1:$((port + 1))" "${display_security[@]}" --headless \
        --frames "${K10_FRAMES:-8}" --size "${K10_SIZE:-512x512}" --out "$out"
    rc=$?
    say "display finished (exit $rc), frames in $out"
    exit $rc
fi
wait "$server"
