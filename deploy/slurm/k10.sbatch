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
# Environment (sbatch --export):
#   K10_MODEL    the model file, readable on the batch host (required)
#   K10_BIN      the K10 binaries, same path on every node (default: build/bin of the submit dir)
#   K10_PORT     clients connect to PORT, the display to PORT+1 (default 5599)
#   K10_TILE     tile side (default 32)
#   K10_DISPLAY  remote (default: serve until cancelled) or headless: render K10_FRAMES (8) views
#                of K10_SIZE (512x512) into K10_OUT (default k10-frames-JOBID), then end the job
# Links are not encrypted yet (the servers bind every interface with --insecure): use it inside
# a trusted cluster network only.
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
case "$mode" in remote | headless) ;; *) say "K10_DISPLAY: expected remote or headless, not '$mode'"; exit 2 ;; esac
host=$(hostname)

pids=()
finish() {
    for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done
    wait 2>/dev/null
}
trap finish EXIT
trap 'say "stopping"; exit 143' TERM INT

"$bin/k10-image-server" --clients "tcp://*:$port" --display "tcp://*:$((port + 1))" --insecure \
    --model "$K10_MODEL" --tile "${K10_TILE:-32}" &
server=$!
pids+=($server)
sleep 0.3
kill -0 "$server" 2>/dev/null || { wait "$server"; say "the image server did not start"; exit 2; }
say "clients endpoint tcp://$host:$port"
say "display endpoint tcp://$host:$((port + 1))"

srun --ntasks="${SLURM_NTASKS:-1}" --cpus-per-task="$threads" --label --kill-on-bad-exit=0 \
    "$bin/k10-raytracer" --server "tcp://$host:$port" --threads "$threads" --insecure &
pids+=($!)
say "${SLURM_NTASKS:-1} clients of $threads threads started"

if [ "$mode" = headless ]; then
    out=${K10_OUT:-k10-frames-${SLURM_JOB_ID:-0}}
    "$bin/k10-display" --server "tcp://127.0.0.1:$((port + 1))" --headless \
        --frames "${K10_FRAMES:-8}" --size "${K10_SIZE:-512x512}" --out "$out"
    rc=$?
    say "display finished (exit $rc), frames in $out"
    exit $rc
fi
wait "$server"
