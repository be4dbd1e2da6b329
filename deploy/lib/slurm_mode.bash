# k10-cluster --slurm (sourced by deploy/k10-cluster): the cluster as one Slurm job
# (deploy/slurm/k10.sbatch), submitted here or run at once inside an existing allocation; the
# display here, or headless inside the job. Uses the launcher's variables and helpers.
sbatch_script=$here/deploy/slurm/k10.sbatch
export K10_MODEL=$model K10_BIN=$bin K10_PORT=$port K10_TILE=$tile
if [ "$curve" = 1 ]; then
    # The job reads the keys from LOGS/keys (the logs are on a file system the batch host
    # shares; the clients' nodes need it too, as they need K10_BIN): one pair per task.
    n_keys=$clients
    [ -n "${SLURM_JOB_ID:-}" ] && [ "${SLURM_NTASKS:-0}" -gt "$n_keys" ] 2>/dev/null && n_keys=$SLURM_NTASKS
    make_keys "$logs/keys" "$n_keys"
    export K10_KEYS=$keys
else
    export K10_KEYS=
fi
if [ "$display_in_job" = 1 ]; then
    export K10_DISPLAY=headless K10_FRAMES=$frames K10_SIZE=${size:-512x512}
    K10_OUT=${out_dir:-$logs/frames}
    mkdir -p "$K10_OUT" && K10_OUT=$(cd "$K10_OUT" && pwd)
    export K10_OUT
else
    export K10_DISPLAY=remote
fi

if [ -n "${SLURM_JOB_ID:-}" ]; then
    # Inside an allocation: this shell is on its first node; the recipe's srun uses the allocation.
    echo "k10-cluster: inside Slurm job $SLURM_JOB_ID: running the recipe here" >&2
    bash "$sbatch_script" > "$logs/slurm-$SLURM_JOB_ID.out" 2>&1 &
    pids+=($!)
    job_log=$logs/slurm-$SLURM_JOB_ID.out
    job_pid=$!
    job_alive() { kill -0 "$job_pid" 2>/dev/null; }
else
    command -v sbatch > /dev/null || die "--slurm: sbatch not found: Slurm is not installed here"
    sinfo -h -o %P > "$logs/sinfo.log" 2>&1 \
        || die "--slurm: no Slurm controller answers: $(tail -n 1 "$logs/sinfo.log")"
    # shellcheck disable=SC2086 # --sbatch-args is a list of arguments
    slurm_job=$(sbatch --parsable --job-name=k10 --ntasks="$clients" --cpus-per-task="$threads" \
        --output="$logs/slurm-%j.out" --export=ALL $sbatch_args "$sbatch_script" 2> "$logs/sbatch.log") \
        || die "--slurm: sbatch refused the job: $(tail -n 1 "$logs/sbatch.log")"
    slurm_job=${slurm_job%%;*}
    echo "k10-cluster: submitted Slurm job $slurm_job" >&2
    job_log=$logs/slurm-$slurm_job.out
    job_state() { scontrol show job -o "$slurm_job" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p'; }
    job_alive() {
        case "$(job_state)" in PENDING | CONFIGURING | RUNNING | COMPLETING | SUSPENDED) return 0 ;; esac
        return 1
    }
fi

if [ "$display_in_job" = 1 ]; then
    # Headless inside the job: wait for it to end; its frames are in K10_OUT.
    announced=0
    while job_alive; do
        if [ "$announced" = 0 ] && [ -e "$K10_OUT/frame_0000.png" ]; then
            awk -v now="$(date +%s.%N)" -v t0="$start_time" \
                'BEGIN { printf "k10-cluster: first complete frame %.2f s after launch\n", now - t0 }' >&2
            announced=1
        fi
        sleep 0.1
    done
    grep -q 'display finished (exit 0)' "$job_log" 2>/dev/null \
        || die "--slurm: the job ended without its frames: $(tail -n 1 "$job_log" 2>/dev/null)"
    echo "k10-cluster: frames in $K10_OUT" >&2
    exit 0
fi

# The display here: wait for the job to print where its server listens.
endpoint=""
waited=0
while [ -z "$endpoint" ]; do
    endpoint=$(sed -n 's/^k10: display endpoint \(tcp:\/\/[^ ]*\)$/\1/p' "$job_log" 2>/dev/null | head -n 1)
    [ -n "$endpoint" ] && break
    job_alive || die "--slurm: the job ended before its server started: $(tail -n 1 "$job_log" 2>/dev/null)"
    waited=$((waited + 1))
    [ $((waited % 100)) = 0 ] && echo "k10-cluster: waiting for the job to start" >&2
    sleep 0.1
done
echo "k10-cluster: the job's display endpoint is $endpoint" >&2
job_watch() { job_alive || die "--slurm: the job ended on its own: $(tail -n 1 "$job_log" 2>/dev/null)"; }
watch_hook=job_watch
if [ "$curve" = 1 ]; then run_display "$endpoint"; else run_display "$endpoint" --insecure; fi
exit $?
