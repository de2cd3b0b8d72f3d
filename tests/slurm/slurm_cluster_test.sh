#!/usr/bin/env bash
# A real single-node Slurm cluster runs a radiopt batch (a ctest):
#   tests/slurm/slurm_cluster_test.sh TOOLS_DIR TESTDATA_DIR
#
# Writes a slurm.conf for this host into a temporary folder, creates a munge
# key, starts munged, slurmctld and slurmd (as root, in the foreground, so
# their pids are known), submits the lamp-box sweep (6 tasks, one at a time)
# with `sbatch --wait`, cancels task 3 with scancel while it runs, checks
# that the other five finished and 3 did not, resubmits and checks that only
# task 3 ran again (the others' task.json unchanged, their logs saying
# "skipped"), merges, and stops every daemon it started, by pid, on any exit.
#
# Exit 77 (ctest: skipped) with a message when this machine cannot run the
# daemons (not root, or slurm-wlm/munge not installed); never in CI (CI=true),
# where that is a failure. Daemons that do not start are a failure.
set -uo pipefail

tools_dir="$(cd "$1" && pwd)"
testdata_dir="$(cd "$2" && pwd)"
skip_or_fail() {
  if [ "${CI:-}" = true ]; then
    echo "slurm test: FAILED: $1 (CI must run this test)" >&2
    exit 1
  fi
  echo "slurm test: SKIPPED: $1"
  exit 77
}
[ "$(id -u)" -eq 0 ] || skip_or_fail "the Slurm daemons need root"
for program in munged mungekey slurmctld slurmd sbatch squeue scancel sinfo; do
  command -v "$program" >/dev/null ||
    skip_or_fail "$program not found (install slurm-wlm and munge; ./setup.sh test does)"
done

work="$(mktemp -d /tmp/radiopt_slurm_test.XXXXXX)"
chmod 755 "$work"
pids=()
stop_daemons() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null
  done
  rm -rf "$work"
}
trap stop_daemons EXIT
fail() {
  echo "slurm test: FAILED: $1" >&2
  for log in munged slurmctld slurmd; do
    [ -f "$work/$log.log" ] && { echo "--- $log.log (last lines)" >&2; tail -n 15 "$work/$log.log" >&2; }
  done
  for log in "$work"/batch/logs/*.out "$work"/batch/tasks/*.failed/log.txt; do
    [ -f "$log" ] && { echo "--- $log (last lines)" >&2; tail -n 5 "$log" >&2; }
  done
  exit 1
}

host="$(hostname -s)"
# Ports away from a system Slurm's 6817/6818; the loopback address, so that
# the test does not depend on how this host's name resolves.
port=$((20000 + RANDOM % 20000))
mkdir -p "$work/state" "$work/spool"
export SLURM_CONF="$work/slurm.conf"
cat > "$SLURM_CONF" <<CONF
ClusterName=radiopttest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$work/munge.socket
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
KillWait=5
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=radiopt Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

t0=$SECONDS
mungekey --create --keyfile="$work/munge.key" >/dev/null 2>&1 || fail "mungekey could not create a key"
chmod 600 "$work/munge.key"
munged --foreground --force --key-file="$work/munge.key" --socket="$work/munge.socket" \
  --pid-file="$work/munged.pid" --log-file="$work/munged.log" --seed-file="$work/munged.seed" \
  >"$work/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 100); do [ -S "$work/munge.socket" ] && break; sleep 0.1; done
[ -S "$work/munge.socket" ] || fail "munged did not start ($(cat "$work/munged.out"))"
slurmctld -D -i -f "$SLURM_CONF" >"$work/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >"$work/slurmd.out" 2>&1 &
pids+=($!)
state=""
for _ in $(seq 120); do
  state="$(sinfo -h -n "$host" -o %T 2>/dev/null | head -n1)"
  [ "$state" = idle ] && break
  sleep 0.5
done
[ "$state" = idle ] || fail "the node did not become idle within 60 s (state '$state')"
echo "slurm test: munged, slurmctld and slurmd up in $((SECONDS - t0)) s on $host"

# The batch: the real radiopt_optimize behind a wrapper that counts runs and
# holds task 3 on its first attempt, so that scancel finds it running.
batch="$work/batch"
cat > "$work/optimize.sh" <<WRAP
#!/bin/sh
for a in "\$@"; do case "\$a" in --out=*) out="\${a#--out=}";; esac; done
task="\$(basename "\$out" | sed 's/^\.\([0-9]*\)\.tmp-.*/\1/')"
echo "\$task" >> "$work/runs.txt"
if [ "\$task" = 3 ] && [ ! -e "$work/held_once" ]; then
  touch "$work/held_once"
  exec sleep 120  # Replaced, so that scancel kills what it waits for.
fi
exec "$tools_dir/radiopt_optimize" "\$@"
WRAP
chmod 755 "$work/optimize.sh"
"$tools_dir/radiopt_batch" plan --manifest="$testdata_dir/batch/lamp_sweep.json" --out="$batch" ||
  fail "plan"
"$tools_dir/radiopt_batch" slurm --out="$batch" --max_parallel=1 --optimizer="$work/optimize.sh" ||
  fail "slurm script"
grep -q '^#SBATCH --array=0-5%1$' "$batch/radiopt_batch.sbatch" || fail "no --array=0-5%1 in the script"

sbatch --parsable --wait "$batch/radiopt_batch.sbatch" >"$work/first.out" 2>"$work/first.err" &
first=$!
for _ in $(seq 600); do [ -e "$work/held_once" ] && break; sleep 0.1; done
[ -e "$work/held_once" ] || fail "task 3 never started ($(cat "$work/first.err"))"
job="$(head -n1 "$work/first.out" | cut -d';' -f1)"
[ -n "$job" ] || fail "sbatch printed no job id"
scancel "${job}_3" || fail "scancel ${job}_3"
wait "$first"
first_status=$?
[ "$first_status" -ne 0 ] || fail "sbatch --wait returned 0 although task 3 was cancelled"
for i in 0 1 2 4 5; do
  [ -f "$batch/tasks/$i/task.json" ] || fail "task $i did not finish in the first submission"
  grep -q '"status": "done"' "$batch/tasks/$i/task.json" || fail "task $i not done"
done
[ ! -e "$batch/tasks/3" ] || fail "the cancelled task 3 has a finished folder"
[ -f "$batch/logs/slurm-${job}_3.out" ] || fail "no log for task 3"
md5sum "$batch"/tasks/{0,1,2,4,5}/task.json >"$work/first.md5"
[ "$(sort "$work/runs.txt" | tr '\n' ' ')" = "0 1 2 3 4 5 " ] || fail "first runs: $(tr '\n' ' ' <"$work/runs.txt")"

sbatch --parsable --wait "$batch/radiopt_batch.sbatch" >"$work/second.out" 2>"$work/second.err" ||
  fail "the resubmission failed: $(cat "$work/second.err")"
second="$(head -n1 "$work/second.out" | cut -d';' -f1)"
[ "$(tr '\n' ' ' <"$work/runs.txt")" = "$(head -n6 "$work/runs.txt" | tr '\n' ' ')3 " ] ||
  fail "the resubmission ran more than task 3: $(tr '\n' ' ' <"$work/runs.txt")"
md5sum --quiet -c "$work/first.md5" || fail "a finished task was rewritten by the resubmission"
grep -q '"status": "done"' "$batch/tasks/3/task.json" || fail "task 3 not done after resubmitting"
for i in 0 1 2 4 5; do
  grep -q "task $i: skipped" "$batch/logs/slurm-${second}_$i.out" || fail "task $i was not skipped"
done
grep -q "task 3: done" "$batch/logs/slurm-${second}_3.out" || fail "task 3 did not run again"

"$tools_dir/radiopt_batch" merge --out="$batch" || fail "merge"
grep -q '"done": 6' "$batch/summary.json" || fail "summary does not count 6 done"
[ -s "$batch/summary.csv" ] || fail "no summary.csv"
echo "slurm test: passed in $((SECONDS - t0)) s (job $job with task 3 cancelled, job $second resumed it)"
