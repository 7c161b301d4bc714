#!/bin/sh
# Start (or stop) a single-node SLURM on this machine for `make test-cluster`: Debian's
# slurm-wlm and munge, one node with this machine's cores, state under $SLURM_ROOT.
# Run as root (CI and this project's machines are); `slurm.sh stop` ends it.
set -eu
SLURM_ROOT=${SLURM_ROOT:-/tmp/demcal-slurm}
CONF=$SLURM_ROOT/slurm.conf

stop() {
    pkill -x slurmd 2>/dev/null || true
    pkill -x slurmctld 2>/dev/null || true
    pkill -x munged 2>/dev/null || true
}

if [ "${1:-start}" = stop ]; then
    stop
    exit 0
fi

stop
mkdir -p "$SLURM_ROOT/state" "$SLURM_ROOT/spool" "$SLURM_ROOT/log" /run/munge /var/log/munge /var/lib/munge
chown munge:munge /run/munge /var/log/munge /var/lib/munge 2>/dev/null || true
[ -s /etc/munge/munge.key ] || /usr/sbin/mungekey --create --force
chown munge:munge /etc/munge/munge.key 2>/dev/null || true
chmod 0400 /etc/munge/munge.key
# munged refuses to run as root unless forced; as the munge user it needs no force
if id munge >/dev/null 2>&1; then
    su -s /bin/sh munge -c /usr/sbin/munged
else
    /usr/sbin/munged --force
fi

HOST=$(hostname -s)
CPUS=$(nproc)
MEMORY_MB=$(awk '/MemTotal/ {print int($2 / 1024 * 0.9)}' /proc/meminfo)
cat > "$CONF" <<CONF
ClusterName=demcal
SlurmctldHost=$HOST
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$SLURM_ROOT/state
SlurmdSpoolDir=$SLURM_ROOT/spool
SlurmctldPidFile=$SLURM_ROOT/slurmctld.pid
SlurmdPidFile=$SLURM_ROOT/slurmd.pid
SlurmctldLogFile=$SLURM_ROOT/log/slurmctld.log
SlurmdLogFile=$SLURM_ROOT/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
MpiDefault=none
SchedulerType=sched/backfill
NodeName=$HOST CPUs=$CPUS RealMemory=$MEMORY_MB State=UNKNOWN
PartitionName=demcal Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF
/usr/sbin/slurmctld -f "$CONF"
/usr/sbin/slurmd -f "$CONF"
# wait until the node takes jobs
for _ in $(seq 1 30); do
    if SLURM_CONF=$CONF sinfo -h -o %t 2>/dev/null | grep -qE '^(idle|mix|alloc)'; then
        echo "SLURM up: $HOST, $CPUS cores, SLURM_CONF=$CONF"
        exit 0
    fi
    sleep 1
done
echo "SLURM did not come up; its logs are in $SLURM_ROOT/log" >&2
SLURM_CONF=$CONF sinfo >&2 || true
exit 1
