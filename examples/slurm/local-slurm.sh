#!/usr/bin/env bash
# Run the Slurm examples end to end on a one-node Slurm cluster started here, on loopback only:
# munged + slurmctld + slurmd with all their files in a scratch folder under /tmp; the sweep as
# a job array of SHARDS shards (sweep.sbatch) and its merge as a dependent job (merge.sbatch);
# then `cmp` of the merged sweep.csv with that of an unsharded run. With ROUGHNESS=1 (the
# default) also a small `railcurve roughness` study as a second array, merged by a dependent
# `sbatch --wrap "railcurve sweep-merge ..."`, compared the same way. Prints one PASS/FAIL line
# per comparison and a last `local-slurm: PASS` or `local-slurm: FAIL ...`; exit 0 on PASS.
# The daemons it started are stopped on exit (by PID, whatever the outcome).
#
# Needs root and, if slurmctld or munged is missing, apt (it runs
# `apt-get update && apt-get install -y slurm-wlm munge`). Tested with Debian 12's slurm-wlm
# 22.05 and munge 0.5.15 without systemd. Not part of CI (.ci/run).
#
#   RAILCURVE=/path/to/railcurve bash examples/slurm/local-slurm.sh
#
# Environment (all optional):
#   RAILCURVE   the binary (default: `railcurve` on PATH)
#   SHARDS      shards of the sweep (default: 4)
#   MODEL VARY LOG CURVES   the sweep, as in sweep.sbatch (default: conventional,
#               'k_px=1e4 lbf/ft:1e7 lbf/ft:50', 1, 2.5,5,10,20: 50 points x 4 curves)
#   ROUGHNESS   1: also the roughness study (default), 0: not
#   ROUGH_SHARDS  shards of the roughness study (default: 2)
#   TIMEOUT     seconds to wait for the jobs (default: 600)
#   WORK        scratch folder (default: a new /tmp/railcurve-slurm.XXXXXX; kept for its logs)
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
RAILCURVE=${RAILCURVE:-railcurve}
SHARDS=${SHARDS:-4}
MODEL=${MODEL:-conventional}
VARY=${VARY:-k_px=1e4 lbf/ft:1e7 lbf/ft:50}
LOG=${LOG:-1}
CURVES=${CURVES:-2.5,5,10,20}
ROUGHNESS=${ROUGHNESS:-1}
ROUGH_SHARDS=${ROUGH_SHARDS:-2}
TIMEOUT=${TIMEOUT:-600}

log() { printf 'local-slurm: %s\n' "$*"; }
fail() {
    printf 'local-slurm: FAIL: %s\n' "$*"
    exit 1
}

if [[ $(id -u) != 0 ]]; then
    fail "needs root (it installs packages and runs munged as the munge user)"
fi
if ! RAILCURVE=$(command -v "$RAILCURVE"); then
    fail "the railcurve binary was not found: set RAILCURVE=/path/to/railcurve"
fi

WORK=${WORK:-$(mktemp -d /tmp/railcurve-slurm.XXXXXX)}
mkdir -p "$WORK"
WORK=$(cd "$WORK" && pwd)
# munged (as the munge user) must reach $WORK/munge, whose parents must not be writable by it.
chmod 711 "$WORK"

# --- what the cleanup undoes -------------------------------------------------------------------
munged_pid=""
ctld_pid=""
slurmd_pid=""
jobs=()
policy_created=0

stop_pid() { # PID NAME: SIGTERM, up to 15 s, then SIGKILL
    local pid=$1 name=$2 i
    [[ -n $pid ]] || return 0
    kill -0 "$pid" 2> /dev/null || return 0
    kill -TERM "$pid" 2> /dev/null || true
    for ((i = 0; i < 30; i++)); do
        kill -0 "$pid" 2> /dev/null || break
        sleep 0.5
    done
    if kill -0 "$pid" 2> /dev/null; then
        log "$name ($pid) did not stop on SIGTERM: SIGKILL"
        kill -KILL "$pid" 2> /dev/null || true
    fi
    wait "$pid" 2> /dev/null || true
    log "stopped $name ($pid)"
}

cleanup() {
    local rc=$? i
    set +e
    if ((${#jobs[@]} > 0)) && [[ -n $ctld_pid ]] && kill -0 "$ctld_pid" 2> /dev/null; then
        # Jobs still queued or running (a failure or an interrupt): cancel them first, so that no
        # slurmstepd or railcurve outlives slurmd.
        if [[ -n $(squeue -h -o %i -j "$(IFS=,; echo "${jobs[*]}")" 2> /dev/null) ]]; then
            log "cancelling jobs ${jobs[*]}"
            scancel "${jobs[@]}" 2> /dev/null
            for ((i = 0; i < 30; i++)); do
                [[ -z $(squeue -h -o %i -j "$(IFS=,; echo "${jobs[*]}")" 2> /dev/null) ]] && break
                sleep 0.5
            done
        fi
    fi
    stop_pid "$slurmd_pid" slurmd
    stop_pid "$ctld_pid" slurmctld
    stop_pid "$munged_pid" munged
    if ((policy_created)); then
        rm -f /usr/sbin/policy-rc.d
    fi
    log "scratch folder (logs, outputs): $WORK"
    log "wall time: $((SECONDS - start_s)) s"
    exit "$rc"
}
start_s=$SECONDS
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# --- packages ---------------------------------------------------------------------------------
if ! command -v slurmctld > /dev/null || ! command -v slurmd > /dev/null || ! command -v munged > /dev/null; then
    log "installing slurm-wlm and munge with apt-get (log: $WORK/apt.log)"
    # Keep the packages' init scripts from starting daemons of their own (no systemd here): a
    # policy-rc.d that denies, unless there already is one. Removed again on exit.
    if [[ ! -e /usr/sbin/policy-rc.d ]]; then
        printf '#!/bin/sh\nexit 101\n' > /usr/sbin/policy-rc.d
        chmod 755 /usr/sbin/policy-rc.d
        policy_created=1
    fi
    export DEBIAN_FRONTEND=noninteractive
    if ! { apt-get update && apt-get install -y slurm-wlm munge; } > "$WORK/apt.log" 2>&1; then
        tail -n 20 "$WORK/apt.log"
        fail "apt-get install slurm-wlm munge failed"
    fi
    if ((policy_created)); then
        rm -f /usr/sbin/policy-rc.d
        policy_created=0
    fi
fi
log "$(slurmctld -V), $(munged -V 2>&1 | head -n 1)"

# --- munge ------------------------------------------------------------------------------------
mdir=$WORK/munge
mkdir -p "$mdir"
# Our own key, so nothing depends on /etc/munge (the package creates one there, too).
dd if=/dev/urandom of="$mdir/munge.key" bs=1024 count=1 status=none
chown -R munge:munge "$mdir"
chmod 711 "$mdir" # 700 is refused: slurmd, slurmctld and the clients need to reach the socket
chmod 400 "$mdir/munge.key"
socket=$mdir/munge.socket
runuser -u munge -- munged --socket="$socket" --key-file="$mdir/munge.key" \
    --pid-file="$mdir/munged.pid" --log-file="$mdir/munged.log" --seed-file="$mdir/munged.seed"
for ((i = 0; i < 20; i++)); do
    [[ -s $mdir/munged.pid ]] && break
    sleep 0.25
done
[[ -s $mdir/munged.pid ]] || fail "munged wrote no pid file (see $mdir/munged.log)"
munged_pid=$(< "$mdir/munged.pid")
if ! munge -n -S "$socket" | unmunge -S "$socket" > /dev/null; then
    fail "munge credential round trip failed (see $mdir/munged.log)"
fi
log "munged running ($munged_pid), socket $socket"

# --- slurm.conf -------------------------------------------------------------------------------
port_free() { [[ -z $(ss -Hltn "sport = :$1" 2> /dev/null) ]]; }
pick_port() { # first free port of the arguments
    local p
    for p in "$@"; do
        if port_free "$p"; then
            echo "$p"
            return 0
        fi
    done
    return 1
}
ctld_port=$(pick_port 6817 16817 26817 36817 46817) || fail "no free port for slurmctld"
slurmd_port=$(pick_port 6818 16818 26818 36818 46818) || fail "no free port for slurmd"

sdir=$WORK/slurm
mkdir -p "$sdir/state" "$sdir/spool" "$WORK/logs"
SLURM_CONF=$sdir/slurm.conf
export SLURM_CONF
cat > "$SLURM_CONF" << EOF
# One-node cluster of local-slurm.sh (railcurve examples/slurm), loopback only.
ClusterName=railcurvelocal
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
DependencyParameters=kill_invalid_depend
ReturnToService=2
MailProg=/bin/true
StateSaveLocation=$sdir/state
SlurmdSpoolDir=$sdir/spool
SlurmctldPidFile=$sdir/slurmctld.pid
SlurmdPidFile=$sdir/slurmd.pid
SlurmctldLogFile=$sdir/slurmctld.log
SlurmdLogFile=$sdir/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF

# --- daemons ----------------------------------------------------------------------------------
slurmctld -D -f "$SLURM_CONF" > "$sdir/slurmctld.stdout" 2>&1 &
ctld_pid=$!
for ((i = 0; i < 60; i++)); do
    scontrol ping > /dev/null 2>&1 && break
    kill -0 "$ctld_pid" 2> /dev/null || fail "slurmctld exited (see $sdir/slurmctld.log)"
    sleep 0.5
done
scontrol ping > /dev/null 2>&1 || fail "slurmctld does not answer (see $sdir/slurmctld.log)"
log "slurmctld running ($ctld_pid), port $ctld_port"

# -N localhost: the node's name in slurm.conf, not this machine's host name.
slurmd -D -N localhost -f "$SLURM_CONF" > "$sdir/slurmd.stdout" 2>&1 &
slurmd_pid=$!
state=""
for ((i = 0; i < 120; i++)); do
    kill -0 "$slurmd_pid" 2> /dev/null || fail "slurmd exited (see $sdir/slurmd.log)"
    state=$(sinfo -h -n localhost -o %T 2> /dev/null || true)
    [[ $state == idle ]] && break
    sleep 0.5
done
if [[ $state != idle ]]; then
    scontrol show node localhost || true
    fail "node localhost is '$state', not idle, after 60 s (see $sdir/slurmd.log)"
fi
log "slurmd running ($slurmd_pid), port $slurmd_port; node localhost idle after $((SECONDS - start_s)) s"

# --- jobs -------------------------------------------------------------------------------------
unset N # the array's task count is the shard count
export RAILCURVE MODEL VARY LOG CURVES
jobid() { echo "${1%%;*}"; } # sbatch --parsable prints JOBID[;CLUSTER]

# Unsharded reference runs, outside Slurm.
ref=$WORK/ref-sweep
sweep_args=(sweep "$MODEL" --vary "$VARY" --curve-deg "$CURVES")
if [[ $LOG == 1 ]]; then
    sweep_args+=(--log)
fi
"$RAILCURVE" "${sweep_args[@]}" --out "$ref" > "$WORK/logs/ref-sweep.out" 2>&1 ||
    fail "the unsharded sweep failed (see $WORK/logs/ref-sweep.out)"

# Small enough for seconds per realisation.
rough_args=(--tangent-m 5 --spiral-ft 30 --curve-m 5 --every-m 1)
rough_env=(REALISATIONS=8 FRA_CLASS=6 MU_RANGE=0.3:0.5 SEED=7)
if [[ $ROUGHNESS == 1 ]]; then
    rref=$WORK/ref-roughness
    "$RAILCURVE" roughness "$MODEL" --realisations 8 --fra-class 6 --mu-range 0.3:0.5 --seed 7 \
        "${rough_args[@]}" --out "$rref" > "$WORK/logs/ref-roughness.out" 2>&1 ||
        fail "the unsharded roughness study failed (see $WORK/logs/ref-roughness.out)"
fi

out=$WORK/sweep
mkdir -p "$out"
sweep_job=$(OUT=$out sbatch --parsable --array=0-$((SHARDS - 1)) --chdir="$WORK" \
    --output="$WORK/logs/sweep-%A_%a.out" "$here/sweep.sbatch") || fail "sbatch sweep.sbatch failed"
sweep_job=$(jobid "$sweep_job")
jobs+=("$sweep_job")
merge_job=$(OUT=$out sbatch --parsable --dependency=afterok:"$sweep_job" --chdir="$WORK" \
    --output="$WORK/logs/merge-%j.out" "$here/merge.sbatch") || fail "sbatch merge.sbatch failed"
merge_job=$(jobid "$merge_job")
jobs+=("$merge_job")
log "submitted sweep array $sweep_job (0-$((SHARDS - 1))), merge $merge_job (afterok:$sweep_job)"

if [[ $ROUGHNESS == 1 ]]; then
    rout=$WORK/roughness
    mkdir -p "$rout"
    rough_job=$(env OUT="$rout" "${rough_env[@]}" sbatch --parsable \
        --array=0-$((ROUGH_SHARDS - 1)) --chdir="$WORK" --output="$WORK/logs/roughness-%A_%a.out" \
        "$here/roughness.sbatch" "${rough_args[@]}") || fail "sbatch roughness.sbatch failed"
    rough_job=$(jobid "$rough_job")
    jobs+=("$rough_job")
    rmerge_job=$(sbatch --parsable --dependency=afterok:"$rough_job" --chdir="$WORK" \
        --output="$WORK/logs/rmerge-%j.out" \
        --wrap "$(printf '%q ' "$RAILCURVE" sweep-merge "$rout")") || fail "sbatch --wrap merge failed"
    rmerge_job=$(jobid "$rmerge_job")
    jobs+=("$rmerge_job")
    log "submitted roughness array $rough_job (0-$((ROUGH_SHARDS - 1))), merge $rmerge_job (--wrap, afterok:$rough_job)"
fi

# No accounting (sacct): read the states from scontrol, one line per job or array task.
job_states() {
    local j
    for j in "${jobs[@]}"; do
        scontrol -o show job "$j" 2> /dev/null | grep -o 'JobState=[A-Z_]*' | cut -d= -f2
    done
}
last=""
deadline=$((SECONDS + TIMEOUT))
while :; do
    # Into a variable first: `... | grep -q` under pipefail fails when grep exits early.
    all=$(job_states)
    states=$(sort <<< "$all" | uniq -c | awk '{printf "%s%s=%s", sep, $2, $1; sep=" "}')
    if [[ $states != "$last" ]]; then
        log "jobs: $states"
        last=$states
    fi
    if ! grep -Eq '^(PENDING|RUNNING|CONFIGURING|COMPLETING|SUSPENDED|REQUEUED|RESIZING)$' <<< "$all"; then
        break
    fi
    ((SECONDS < deadline)) || fail "jobs not done after $TIMEOUT s: $states"
    sleep 1
done
expected=$((SHARDS + 1))
[[ $ROUGHNESS == 1 ]] && expected=$((expected + ROUGH_SHARDS + 1))
completed=$(grep -c '^COMPLETED$' <<< "$all" || true)
if [[ $completed != "$expected" ]]; then
    for j in "${jobs[@]}"; do
        scontrol -o show job "$j" | while read -r record; do
            grep -o '\<JobId=[^ ]*\|ArrayTaskId=[^ ]*\|JobState=[^ ]*\|ExitCode=[^ ]*\|Reason=[^ ]*' <<< "$record" | paste -sd' '
        done
    done
    fail "$completed of $expected jobs COMPLETED (logs: $WORK/logs)"
fi

# --- comparisons ------------------------------------------------------------------------------
result=0
check() { # NAME SHARDED REFERENCE
    if cmp -s "$2" "$3"; then
        printf 'PASS %s: %s == %s (%s bytes)\n' "$1" "$2" "$3" "$(wc -c < "$2")"
    else
        printf 'FAIL %s: %s differs from %s\n' "$1" "$2" "$3"
        result=1
    fi
}
shards_found=$(find "$out" -maxdepth 1 -name "shard-*-of-$(printf '%05d' "$SHARDS").json" | wc -l)
if [[ $shards_found == "$SHARDS" ]]; then
    printf 'PASS sweep: %s shard files from %s array tasks\n' "$shards_found" "$SHARDS"
else
    printf 'FAIL sweep: %s shard files, expected %s\n' "$shards_found" "$SHARDS"
    result=1
fi
check "sweep sweep.csv" "$out/sweep.csv" "$ref/sweep.csv"
if [[ $ROUGHNESS == 1 ]]; then
    for f in percentiles.csv realisations.csv convergence.csv; do
        check "roughness $f" "$rout/$f" "$rref/$f"
    done
fi
if ((result == 0)); then
    log "PASS"
else
    fail "the merged reports differ from the unsharded ones"
fi
