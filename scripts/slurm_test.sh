#!/usr/bin/env bash
# make test-slurm: a one-node Slurm cluster on localhost (munge + slurmctld + slurmd, configured in
# a temporary folder), a job array of 4 shards of a small verify batch, the shards merged, and the
# merged result compared with the same batch run without Slurm. Stops what it started.
# Usage: scripts/slurm_test.sh [path/to/quadnav]      (as root; Debian's slurm-wlm and munge)
set -euo pipefail
cd "$(dirname "$0")/.."
Q=$(realpath "${1:-build/quadnav}")
T=$(mktemp -d /tmp/quadnav-slurm.XXXXXX)
chmod 755 "$T"
started_munge=0
cleanup() {
  for pid in "$T"/slurmd.pid "$T"/slurmctld.pid; do
    [ -f "$pid" ] && kill "$(cat "$pid")" 2>/dev/null || true
  done
  if [ "$started_munge" = 1 ] && [ -f /run/munge/munged.pid ]; then
    kill "$(cat /run/munge/munged.pid)" 2>/dev/null || true
  fi
  sleep 1
  rm -rf "$T"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; for f in "$T"/*.log; do [ -f "$f" ] && { echo "== $f"; tail -20 "$f"; }; done; exit 1; }

# munge: a key, its run directory, the daemon as the munge user (unless one is running).
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  [ -s /etc/munge/munge.key ] || { dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 status=none; }
  chown munge:munge /etc/munge/munge.key && chmod 400 /etc/munge/munge.key
  mkdir -p /run/munge /var/lib/munge /var/log/munge && chown munge:munge /run/munge /var/lib/munge /var/log/munge
  su -s /bin/sh munge -c "/usr/sbin/munged" || fail "munged did not start"
  started_munge=1
  for _ in $(seq 20); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.5; done
  munge -n | unmunge >/dev/null || fail "munge does not answer"
fi

host=$(hostname -s)
cpus=$(nproc)
port=$((20000 + RANDOM % 20000))
mkdir -p "$T/spool" "$T/state"
cat > "$T/slurm.conf" <<CONF
ClusterName=quadnav-test
SlurmctldHost=$host
SlurmUser=root
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$T/slurm.conf"
/usr/sbin/slurmctld -f "$SLURM_CONF" || fail "slurmctld did not start"
/usr/sbin/slurmd -f "$SLURM_CONF" || fail "slurmd did not start"
for _ in $(seq 60); do
  sinfo -h -o %T 2>/dev/null | grep -qE '^idle' && break
  sleep 1
done
sinfo -h -o %T | grep -qE '^idle' || fail "the node did not become idle: $(sinfo 2>&1)"

# The job array: 4 shards of a 12-run batch, 1 core each.
job=$(sbatch --parsable --array=0-3 --cpus-per-task=1 --output="$T/verify-%a.log" \
  --export=ALL,SHARDS=4,RUNS=12,OBSTACLES=1-4,SEED=11,QUADNAV="$Q",OUT_DIR="$T" \
  scripts/verify_slurm.sbatch) || fail "sbatch refused the job"
for _ in $(seq 600); do
  [ -z "$(squeue -h -j "$job" 2>/dev/null)" ] && break
  sleep 1
done
[ -z "$(squeue -h -j "$job")" ] || fail "the job array did not finish in 10 minutes"
for i in 0 1 2 3; do [ -s "$T/results-$i.jsonl" ] || fail "shard $i wrote no results"; done
"$Q" verify --merge "$T"/results-*.jsonl --out "$T/merged.jsonl" > /dev/null || true
"$Q" verify --runs 12 --obstacles 1-4 --perturb 0.2 --seed 11 --jobs 2 --out "$T/direct.jsonl" \
  > /dev/null 2>&1 || true
# Equal run for run in everything that does not depend on the machine's timing.
python3 - "$T/merged.jsonl" "$T/direct.jsonl" <<'PY' || fail "merged and direct results differ"
import json, sys
def load(p):
    out = {}
    for line in open(p):
        j = json.loads(line)
        j.pop("compute", None); j.pop("step_times_s", None)
        out[j["run"]] = j
    return out
a, b = load(sys.argv[1]), load(sys.argv[2])
assert sorted(a) == list(range(12)), sorted(a)
bad = [r for r in a if a[r] != b.get(r)]
if bad:
    print("runs that differ:", bad); sys.exit(1)
print(f"slurm: {len(a)} runs from 4 array tasks equal the direct batch")
PY
echo "slurm test: 1 passed, 0 failed"
