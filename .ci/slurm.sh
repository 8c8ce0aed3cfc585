#!/usr/bin/env bash
# The user guide's Slurm job-array recipe (docs/src/clusters.md), run for real on this machine.
#
# Installs Slurm (Debian's slurm-wlm with munge) if it is missing, starts a one-node cluster on
# localhost (munged, slurmctld -D and slurmd -D as root, with their sockets, state, spool, logs and
# config in a temporary directory), builds the release binary, submits the guide's
# `sbatch --array` example for a 40-point grid in 4 shards, waits for the array, runs
# `vibrobot sweep merge` and checks the merged sweep.csv against the unsharded sweep byte for byte.
# Stops the daemons it started on every exit; exits non-zero on any failure.
#
# Needs root and apt-get (Debian or Ubuntu). Environment:
#   VIBROBOT        binary to use (default: build target/release/vibrobot)
#   SLURM_TIMEOUT_S seconds to wait for the node to come up and for the array to finish (default 300)
#   SLURM_PORT      slurmctld port; slurmd uses the next one (default 6817)
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$(pwd)

timeout_s=${SLURM_TIMEOUT_S:-300}
port=${SLURM_PORT:-6817}
shards=4
scenario=scenarios/solenoid_damped.toml
vary=(--vary excitation.frequency_hz=2:12:10 --vary robot.delta0=0.002:0.02:4)

fail() {
    echo "slurm.sh: FAILED: $*" >&2
    exit 1
}

[[ $(id -u) -eq 0 ]] || fail "must run as root (it installs packages and runs slurmd as root)"
[[ $timeout_s =~ ^[1-9][0-9]*$ ]] || fail "SLURM_TIMEOUT_S must be a positive integer of seconds, got '$timeout_s'"
[[ $port =~ ^[1-9][0-9]*$ ]] && ((port < 65535)) || fail "SLURM_PORT must be a port below 65535, got '$port'"

# --- install -------------------------------------------------------------------------------------
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null ||
    ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
    command -v apt-get >/dev/null || fail "Slurm is not installed and there is no apt-get to install it"
    echo "slurm.sh: installing slurm-wlm and munge from the Debian packages"
    export DEBIAN_FRONTEND=noninteractive
    pkgs=(slurm-wlm munge)
    apt-get install -y --no-install-recommends "${pkgs[@]}" >/dev/null ||
        { apt-get update >/dev/null && apt-get install -y --no-install-recommends "${pkgs[@]}" >/dev/null; } ||
        fail "apt-get install ${pkgs[*]} failed"
fi
[[ -r /etc/munge/munge.key ]] || fail "no munge key at /etc/munge/munge.key (the munge package creates it)"
echo "slurm.sh: $(slurmctld -V), $(munged --version 2>&1 | awk '{print $1; exit}')"

# --- binary --------------------------------------------------------------------------------------
if [[ -n ${VIBROBOT:-} ]]; then
    bin=$(realpath -e "$VIBROBOT") || fail "VIBROBOT='$VIBROBOT' does not exist"
else
    cargo build --release --locked -p vibrobot-cli --no-default-features || fail "cargo build --release"
    bin=$repo/target/release/vibrobot
fi
[[ -x $bin ]] || fail "VIBROBOT='$bin' is not an executable"

# --- cluster -------------------------------------------------------------------------------------
work=$(mktemp -d /tmp/vibrobot-slurm.XXXXXX)
pids=()
jobid=
ok=0
cleanup() {
    set +e
    if [[ -n $jobid ]]; then
        # Cancel the array and give slurmd a moment to end its tasks before the daemons stop.
        scancel "$jobid" 2>/dev/null
        for _ in {1..20}; do
            [[ -z $(squeue -h -j "$jobid" -o %i 2>/dev/null) ]] && break
            sleep 0.5
        done
    fi
    for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null; done
    for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null; done
    if ((ok)); then
        rm -rf "$work"
    else
        for log in "$work"/*.log "$work"/job/*.out; do
            [[ -f $log ]] && { echo "--- $log (last 20 lines)"; tail -n 20 "$log"; } >&2
        done
        echo "slurm.sh: kept $work for inspection" >&2
    fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM HUP

mkdir -p "$work"/{state,spool,job}
up=$SECONDS
# A private munged: its own socket, so that a system munged (if any) is neither used nor disturbed.
# The daemons run in the foreground, their output (their log) goes to $work/NAME.log.
munged --socket="$work/munge.socket" --pid-file="$work/munged.pid" --log-file=/dev/null \
    --seed-file="$work/munge.seed" --key-file=/etc/munge/munge.key --foreground --force \
    >"$work/munged.log" 2>&1 &
pids+=($!)

export SLURM_CONF=$work/slurm.conf
cat >"$SLURM_CONF" <<EOF
ClusterName=vibrobot-ci
SlurmctldHost=localhost
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge.socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=ci Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF

# Wait for munged before the Slurm daemons, which need it to authenticate.
deadline=$((SECONDS + timeout_s))
until [[ -S $work/munge.socket ]]; do
    kill -0 "${pids[0]}" 2>/dev/null || fail "munged exited at start-up"
    ((SECONDS < deadline)) || fail "munged did not create its socket within ${timeout_s} s"
    sleep 0.2
done
slurmctld -D -f "$SLURM_CONF" >"$work/slurmctld.log" 2>&1 &
pids+=($!)
slurmd -D -N localhost -f "$SLURM_CONF" >"$work/slurmd.log" 2>&1 &
pids+=($!)

# Wait for the node to be idle (slurmd registered with slurmctld).
until [[ $(sinfo -h -n localhost -o %t 2>/dev/null) == idle ]]; do
    for pid in "${pids[@]}"; do kill -0 "$pid" 2>/dev/null || fail "a daemon (pid $pid) exited at start-up"; done
    ((SECONDS < deadline)) || fail "the node did not become idle within ${timeout_s} s: $(sinfo -h -N -o '%N %T %E' 2>&1)"
    sleep 0.5
done
echo "slurm.sh: one-node cluster up after $((SECONDS - up)) s: $(sinfo -h -o '%P %D %c %t')"

# --- the guide's job array -----------------------------------------------------------------------
# job.sh is the guide's line, with this grid and $shards shards.
cat >"$work/job/job.sh" <<EOF
#!/usr/bin/env bash
set -euo pipefail
cd "$repo"
"$bin" sweep $scenario ${vary[*]} \\
    --shard "\$SLURM_ARRAY_TASK_ID/$shards" --out "$work/parts"
EOF
start=$SECONDS
jobid=$(sbatch --parsable --array=0-$((shards - 1)) --cpus-per-task=1 --job-name=vibrobot-sweep \
    --output="$work/job/slurm-%A_%a.out" "$work/job/job.sh") || fail "sbatch refused the job array"
echo "slurm.sh: submitted array job $jobid (tasks 0-$((shards - 1)))"

deadline=$((SECONDS + timeout_s))
while [[ -n $(squeue -h -j "$jobid" -o %i 2>/dev/null) ]]; do
    ((SECONDS < deadline)) || fail "array job $jobid not finished within ${timeout_s} s: $(squeue -h -j "$jobid" -o '%i %T %R' | paste -sd ';')"
    sleep 1
done
# Without accounting, finished jobs stay visible to scontrol for MinJobAge (300 s).
states=$(scontrol -o show job "$jobid" | grep -o 'JobState=[A-Z_]* .*ExitCode=[0-9:]*' |
    sed 's/JobState=\([A-Z_]*\) .*ExitCode=\([0-9:]*\)/\1 \2/' | sort | uniq -c | tr -s ' \n' ' ')
echo "slurm.sh: array finished in $((SECONDS - start)) s, tasks by state and exit code:$states"
[[ $(scontrol -o show job "$jobid" | grep -c 'JobState=COMPLETED .*ExitCode=0:0') -eq $shards ]] ||
    fail "not all $shards tasks of job $jobid COMPLETED with exit code 0: $states"
jobid=

# --- merge and compare ---------------------------------------------------------------------------
"$bin" sweep merge "$work/parts" --out "$work/merged" || fail "vibrobot sweep merge"
"$bin" sweep "$scenario" "${vary[@]}" --out "$work/full" || fail "the unsharded vibrobot sweep"
rows=$(($(wc -l <"$work/full/sweep.csv") - 1))
((rows == 40)) || fail "the unsharded sweep.csv has $rows rows, expected 40"
cmp "$work/full/sweep.csv" "$work/merged/sweep.csv" ||
    fail "merged sweep.csv differs from the unsharded one ($work/merged/sweep.csv vs $work/full/sweep.csv)"
echo "slurm.sh: OK: merged sweep.csv of $shards Slurm array tasks is byte-identical to the unsharded one ($rows rows); ${SECONDS} s in all"
ok=1
