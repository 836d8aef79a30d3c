#!/usr/bin/env bash
# A one-node SLURM cluster on this machine, for the cluster test (tests/test_cluster.py).
#
#   tools/slurm_local.sh start          install slurm-wlm and munge if missing, write slurm.conf,
#                                       start munged, slurmctld and slurmd, wait until the node is idle
#   tools/slurm_local.sh stop           stop the daemons this script started
#   tools/slurm_local.sh run CMD [ARG]  start, run CMD, stop (also when CMD fails); CMD's exit status
#
# Needs root (apt-get, daemons run as root). No cgroups: proctrack/linuxproc and task/none.
# No accounting database: `sacct` has nothing to report, so job status comes from `squeue`
# (MinJobAge keeps finished jobs visible to it for MIN_JOB_AGE seconds).
# slurm.conf goes to its default place, /etc/slurm/slurm.conf: the executor plugin's job step
# removes every SLURM_* variable, SLURM_CONF too, before its inner `srun`, so a config elsewhere
# is not found inside the job. An existing slurm.conf that this script did not write is left alone
# (start fails). State, logs and pid files live in SLURM_LOCAL_DIR (default /tmp/slurm_local).
set -euo pipefail
export PATH="$PATH:/usr/sbin:/sbin"  # the daemons live in sbin

DIR="${SLURM_LOCAL_DIR:-/tmp/slurm_local}"
CONF=/etc/slurm/slurm.conf
MARK="# written by tools/slurm_local.sh"
MIN_JOB_AGE=600          # seconds a finished job stays visible to squeue
IDLE_TIMEOUT=60          # seconds to wait for the node to come up idle

log() { echo "slurm_local: $*" >&2; }

install_packages() {
    local missing=()
    command -v slurmctld >/dev/null || missing+=(slurmctld)
    command -v slurmd >/dev/null || missing+=(slurmd)
    command -v sbatch >/dev/null || missing+=(slurm-client)
    command -v munged >/dev/null || missing+=(munge)
    if ((${#missing[@]})); then
        log "installing slurm-wlm munge (missing: ${missing[*]})"
        apt-get update -qq
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
    fi
}

# This machine's CPUs (nproc) and memory in MB (free), the node's configured size.
write_conf() {
    local node cpus mem
    node="$(hostname -s)"
    cpus="$(nproc)"
    mem="$(free -m | awk '/^Mem:/ {print $2}')"
    if [[ -f $CONF ]] && ! grep -qF "$MARK" "$CONF"; then
        log "$CONF exists and was not written by this script; not replacing it"
        return 1
    fi
    mkdir -p "$DIR/state" "$DIR/spool" "$(dirname "$CONF")"
    cat >"$CONF" <<EOF
$MARK: one node, no cgroups, no accounting
ClusterName=local
SlurmctldHost=$node(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
ReturnToService=2
MinJobAge=$MIN_JOB_AGE
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/slurmctld.log
SlurmdLogFile=$DIR/slurmd.log
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
    log "wrote $CONF (node $node, $cpus CPUs, $mem MB)"
}

# munged as root (--force): a munged that already answers on the default socket is used instead
start_munge() {
    if munge -n >/dev/null 2>&1; then
        log "using the running munged"
        return
    fi
    mkdir -p /run/munge /var/lib/munge /etc/munge
    [[ -s /etc/munge/munge.key ]] || mungekey --create --keyfile /etc/munge/munge.key
    chmod 0400 /etc/munge/munge.key
    munged --force --log-file "$DIR/munged.log" --pid-file "$DIR/munged.pid"
}

wait_idle() {
    local waited=0
    until sinfo -h -N -o %T 2>/dev/null | grep -qx idle; do
        if ((waited >= IDLE_TIMEOUT)); then
            log "node not idle after ${IDLE_TIMEOUT}s: $(sinfo -N 2>&1 | tr '\n' ' ')"
            tail -n 20 "$DIR/slurmctld.log" "$DIR/slurmd.log" >&2 || true
            return 1
        fi
        sleep 1
        waited=$((waited + 1))
    done
    log "node idle after ${waited}s: $(sinfo --version)"
}

start() {
    install_packages
    mkdir -p "$DIR"
    write_conf
    start_munge
    slurmctld -c -f "$CONF"   # -c: a clean start, no jobs from an earlier run
    slurmd -f "$CONF" -N "$(hostname -s)"
    wait_idle
}

# Stops what start() started: by the pid files in $DIR, never by process name.
stop() {
    local name pid
    for name in slurmd slurmctld munged; do
        [[ -f $DIR/$name.pid ]] || continue
        pid="$(cat "$DIR/$name.pid")"
        if kill -0 "$pid" 2>/dev/null; then
            kill "$pid"
            for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
            log "stopped $name (pid $pid)"
        fi
        rm -f "$DIR/$name.pid"
    done
}

case "${1:-}" in
    start) start ;;
    stop) stop ;;
    run)
        shift
        (($#)) || { echo "usage: $0 run CMD [ARG...]" >&2; exit 2; }
        trap stop EXIT
        start
        "$@"
        ;;
    *) echo "usage: $0 start | stop | run CMD [ARG...]" >&2; exit 2 ;;
esac
