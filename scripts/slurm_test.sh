#!/usr/bin/env bash
# Runs the Slurm array job of docs/scale-out.md on a single-node Slurm cluster started here
# (munged, slurmctld, slurmd on localhost, configs and state in a temporary directory,
# stopped on exit), merges the shards and compares the result byte for byte with one
# unsharded run.
#
#   scripts/slurm_test.sh [BIN]     BIN: the geardyn binary (default target/release/geardyn)
#
# Needs root (slurmd starts job steps as the submitting user) and Debian's slurm-wlm and
# munge packages; builds nothing. Exit 0 only if the merged chart equals the single run.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
bin=$(realpath -m "${1:-$repo/target/release/geardyn}")
doc=$repo/docs/scale-out.md
shards=3
# the chart of the test: small, so that the four runs take seconds
chart_args=("$repo/data/paper/fig04.json" --x omega:0.5:1.0 --y eps:0:0.2 --grid 6:4)
wait_s=60    # bound on each daemon's start
job_s=300    # bound on the array job

export PATH=$PATH:/usr/sbin:/sbin    # munged, slurmctld and slurmd live in sbin

fail() { echo "slurm test: FAIL: $*" >&2; exit 1; }
[ -x "$bin" ] || fail "no geardyn binary at $bin (build it with cargo build --release)"
for tool in munged mungekey slurmctld slurmd sbatch scontrol sinfo squeue scancel python3; do
  command -v "$tool" >/dev/null || fail "$tool not found (apt-get install slurm-wlm munge)"
done
[ "$(id -u)" = 0 ] || fail "must run as root (slurmd launches the job steps)"

tmp=$(mktemp -d /tmp/geardyn-slurm.XXXXXX)
# munged wants its socket's directories searchable by all and its key private
chmod 755 "$tmp"
mkdir -m 700 "$tmp/key"
mkdir -m 755 "$tmp/run"
mkdir "$tmp/ctld" "$tmp/spool" "$tmp/log" "$tmp/bin" "$tmp/work"
pids=()
sbatch_pid=
job_done=

logs() {
  local f
  for f in "$tmp"/log/*.log; do
    [ -s "$f" ] || continue
    echo "---- $f (last 40 lines)" >&2
    tail -n 40 "$f" >&2
  done
}
cleanup() {
  local rc=$? p i
  trap - EXIT INT TERM
  if [ -n "$sbatch_pid" ]; then kill "$sbatch_pid" 2>/dev/null || true; fi
  if [ -z "$job_done" ] && [ -s "$tmp/jobid" ]; then
    # cancel and let slurmd end the job steps before it stops (at most 15 s)
    jobid=$(cut -d';' -f1 "$tmp/jobid")
    scancel "$jobid" 2>/dev/null || true
    for _ in $(seq 30); do squeue -h -j "$jobid" 2>/dev/null | grep -q . || break; sleep 0.5; done
  fi
  [ "$rc" = 0 ] || logs
  # stop in reverse start order: slurmd, slurmctld, munged
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
    p=${pids[i]}
    kill "$p" 2>/dev/null || continue
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$p" 2>/dev/null || true
    wait "$p" 2>/dev/null || true
  done
  rm -rf "$tmp"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# wait_for WHAT SECONDS CMD...: poll CMD every 0.5 s until it succeeds or the time is up
wait_for() {
  local what=$1 limit=$2 t=0
  shift 2
  until "$@" >/dev/null 2>&1; do
    t=$((t + 1))
    [ "$t" -le $((2 * limit)) ] || fail "$what not ready after ${limit} s"
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null || fail "a daemon exited while waiting for $what"; done
    sleep 0.5
  done
}

# two free TCP ports on localhost for slurmctld and slurmd
read -r ctld_port slurmd_port < <(python3 -c '
import socket
ss = [socket.socket() for _ in range(2)]
for s in ss: s.bind(("127.0.0.1", 0))
print(*(s.getsockname()[1] for s in ss))')

# node line with the machine's real CPUs and memory, under the name localhost
hw=$(slurmd -C | head -n 1 | sed 's/^NodeName=[^ ]* //')
cat >"$tmp/slurm.conf" <<EOF
ClusterName=geardyn-test
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
CommunicationParameters=NoCtldInAddrAny,NoInAddrAny
MailProg=/bin/true
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$tmp/run/munge.socket
StateSaveLocation=$tmp/ctld
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/run/slurmctld.pid
SlurmdPidFile=$tmp/run/slurmd.pid
SlurmctldDebug=info
SlurmdDebug=info
PlugStackConfig=$tmp/plugstack.conf
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobContainerType=job_container/none
SwitchType=switch/none
MpiDefault=none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
NodeName=localhost NodeAddr=127.0.0.1 $hw State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
: >"$tmp/plugstack.conf"
export SLURM_CONF=$tmp/slurm.conf

echo "slurm test: cluster in $tmp (ports $ctld_port, $slurmd_port; node: $hw)"
mungekey --create --keyfile="$tmp/key/munge.key"
munged --foreground --key-file="$tmp/key/munge.key" --socket="$tmp/run/munge.socket" \
  --pid-file="$tmp/run/munged.pid" --seed-file="$tmp/key/munged.seed" \
  >>"$tmp/log/munged.log" 2>&1 &
pids+=($!)
wait_for munged "$wait_s" test -S "$tmp/run/munge.socket"

slurmctld -D -c -f "$tmp/slurm.conf" >>"$tmp/log/slurmctld.log" 2>&1 &
pids+=($!)
wait_for slurmctld "$wait_s" sh -c 'scontrol ping | grep -q "is UP"'

slurmd -D -N localhost -f "$tmp/slurm.conf" >>"$tmp/log/slurmd.log" 2>&1 &
pids+=($!)
wait_for "node localhost (idle)" "$wait_s" sh -c 'sinfo -h -n localhost -o %T | grep -qx idle'
# the daemons listen on the loopback address only (no IPv4 wildcard, no IPv6 socket)
for port in "$ctld_port" "$slurmd_port"; do
  hex=$(printf '%04X' "$port")
  listen=$(awk -v p=":$hex" '$4 == "0A" && substr($2, length($2) - 4) == p { print $2 }' \
    /proc/net/tcp /proc/net/tcp6 2>/dev/null)
  [ "$listen" = "0100007F:$hex" ] || fail "port $port: listening on '${listen:-nothing}', not 127.0.0.1 alone"
done
echo "slurm test: cluster up after ${SECONDS} s, listening on 127.0.0.1:$ctld_port and :$slurmd_port"

# the array job script exactly as docs/scale-out.md shows it (the block that starts with
# "# chart.sbatch"), and a geardyn on PATH for it (sbatch passes the environment on)
awk '/^```bash$/ { inb = 1; n = 0; buf = ""; next }
     /^```$/ && inb { if (ok) { printf "%s", buf; exit } inb = 0; next }
     inb { n++; buf = buf $0 "\n"; if (n == 2 && $0 ~ /^# chart\.sbatch/) ok = 1 }' \
  "$doc" >"$tmp/work/chart.sbatch"
[ -s "$tmp/work/chart.sbatch" ] || fail "no '# chart.sbatch' script block in $doc"
ln -s "$bin" "$tmp/bin/geardyn"
export PATH=$tmp/bin:$PATH

cd "$tmp/work"
mkdir -p shards
# the command line overrides the script's --array (N shards) and --cpus-per-task (the
# script asks for 4 CPUs, more than a small test machine may have)
# --wait: sbatch returns when every task ended, with the highest exit code of the tasks;
# --parsable prints the job id at submission, so a job that outlives the bound or an
# interrupted test is cancelled; run in the background so that a signal is not held up
timeout "$job_s" sbatch --parsable --wait --array=1-$shards --cpus-per-task=1 \
  chart.sbatch "${chart_args[@]}" >"$tmp/jobid" &
sbatch_pid=$!
rc=0
wait "$sbatch_pid" || rc=$?
sbatch_pid=
jobid=$(cut -d';' -f1 "$tmp/jobid")
[ "$rc" != 124 ] || fail "array job ${jobid:-?} still running after ${job_s} s"
for f in shards/*.log; do [ -e "$f" ] || continue; echo "---- $f"; cat "$f"; done
[ "$rc" = 0 ] || fail "array job ${jobid:-?} failed (sbatch --wait exit $rc)"
job_done=1
echo "slurm test: array job done after ${SECONDS} s"

geardyn merge shards/chart-*.json --out merged.json --svg merged.svg
geardyn chart "${chart_args[@]}" --out single.json
grep -q '<svg' merged.svg || fail "merge wrote no SVG"
cmp merged.json single.json || fail "the merged shards differ from the single run"
echo "slurm test: ok: $shards Slurm shards merged equal the single run byte for byte (${SECONDS} s)"
