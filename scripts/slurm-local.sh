#!/usr/bin/env bash
# A single-node Slurm cluster on localhost, for the tests labelled `slurm` and for trying
# `sweep submit` on one machine: munged, slurmctld and slurmd from Debian's slurm-wlm and munge,
# run as root without systemd, everything (configuration, state, logs, munge key and socket) in one
# private folder.
#
#   bash scripts/slurm-local.sh up       start it (idempotent); prints the SLURM_CONF to export
#   bash scripts/slurm-local.sh down     cancel its jobs, stop exactly the daemons it started
#   bash scripts/slurm-local.sh status   say whether it is up
#
# The folder is $FISHERKIT_SLURM_DIR (default /tmp/fisherkit-slurm; keep it short: munge's socket
# path is limited to ~108 characters); clients need SLURM_CONF=$FISHERKIT_SLURM_DIR/slurm.conf.
# Ports 6817/6818 unless taken (then the next free pair, said on stdout), bound to 127.0.0.1.
# The packages: scripts/install-deps.sh. The recipe and its pitfalls: ../shared/reference/slurm.md.
set -euo pipefail

dir="${FISHERKIT_SLURM_DIR:-/tmp/fisherkit-slurm}"
conf="$dir/slurm.conf"
export SLURM_CONF="$conf"   # every client call needs it; the daemons pass it on to job steps
daemons=(slurmd slurmctld munged)  # stop order

say() { echo "slurm-local: $*"; }
die() { echo "slurm-local: $*" >&2; exit 1; }

pid_of() {  # the pid a daemon of ours recorded, if that process is alive
  local f="$dir/run/$1.pid" p
  [ -s "$f" ] || return 1
  p="$(tr -dc '0-9' < "$f")"
  [ -n "$p" ] && kill -0 "$p" 2>/dev/null && echo "$p"
}

port_free() { ! ss -Htln "sport = :$1" 2>/dev/null | grep -q .; }

wait_until() {  # wait_until SECONDS COMMAND...: polls every 0.2 s
  local deadline=$((SECONDS + $1)); shift
  until "$@" >/dev/null 2>&1; do
    [ "$SECONDS" -lt "$deadline" ] || return 1
    sleep 0.2
  done
}

node_idle() { [ "$(sinfo -h -o %T 2>/dev/null | head -n1)" = idle ]; }

# Processes of our cluster's jobs that outlived its daemons (slurmstepd daemonises into its own
# session): the job steps and job processes whose environment holds exactly our SLURM_CONF (the
# daemons pass it on; job processes also carry SLURM_JOB_ID). Found by that, never by name.
leftovers() {
  local f p
  while IFS= read -r f; do
    p="${f#/proc/}"; p="${p%/environ}"
    [ "$p" != "$$" ] || continue
    if { tr '\0' ' ' < "/proc/$p/cmdline"; } 2>/dev/null | grep -q '^slurmstepd' ||
       grep -qzE '^SLURM_JOB_ID=' "$f" 2>/dev/null; then
      echo "$p"
    fi
  done < <(grep -lzxF "SLURM_CONF=$conf" /proc/[0-9]*/environ 2>/dev/null)
}

up() {
  [ "$(id -u)" -eq 0 ] || die "run as root (the daemons run as root: SlurmUser=root)"
  for t in munged slurmctld slurmd sinfo; do
    command -v "$t" >/dev/null || die "$t not found: bash scripts/install-deps.sh"
  done
  if pid_of slurmctld >/dev/null && pid_of slurmd >/dev/null && pid_of munged >/dev/null; then
    say "already up ($conf)"
    echo "export SLURM_CONF=$conf"
    return 0
  fi
  [ -z "$(pid_of munged || pid_of slurmctld || pid_of slurmd || true)" ] || down
  rm -rf "$dir/state" "$dir/run" "$dir/log"
  mkdir -p "$dir/state/ctld" "$dir/state/slurmd" "$dir/log" "$dir/run" "$dir/munge"
  chmod 755 "$dir" "$dir/run"         # munged refuses a socket folder without o+x
  chmod 700 "$dir/munge"
  [ -s "$dir/munge/munge.key" ] || dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
  chmod 600 "$dir/munge/munge.key"

  local ctld_port=6817 tries=0
  until port_free "$ctld_port" && port_free "$((ctld_port + 1))"; do
    ctld_port=$((ctld_port + 10)); tries=$((tries + 1))
    [ "$tries" -lt 20 ] || die "no free port pair found from 6817 on"
  done
  [ "$ctld_port" -eq 6817 ] || say "ports 6817/6818 are taken: using $ctld_port/$((ctld_port + 1))"

  local node cpus mem
  node="$(hostname -s)"
  cpus="$(nproc)"
  mem="$(awk '/^MemAvailable:/ {print int($2 / 1024 * 0.8)}' /proc/meminfo)"
  cat > "$conf" <<EOF
# Written by scripts/slurm-local.sh: a single-node cluster on localhost for tests.
ClusterName=fisherkit
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$((ctld_port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/run/munge.socket.2
CommunicationParameters=NoInAddrAny,NoCtldInAddrAny
StateSaveLocation=$dir/state/ctld
SlurmdSpoolDir=$dir/state/slurmd
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0
MpiDefault=none
SwitchType=switch/none
SlurmdParameters=config_overrides
ReturnToService=2
MinJobAge=600
KillWait=5
MailProg=/bin/true
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF

  munged --socket="$dir/run/munge.socket.2" --key-file="$dir/munge/munge.key" \
    --pid-file="$dir/run/munged.pid" --log-file="$dir/log/munged.log" \
    --seed-file="$dir/munge/munged.seed" \
    || { cat "$dir/log/munged.log" >&2 2>/dev/null; die "munged did not start"; }
  wait_until 10 pid_of munged || die "munged did not write its pid file"
  slurmctld -f "$conf" || { down; die "slurmctld did not start (see $dir/log/slurmctld.log)"; }
  slurmd -f "$conf" -N "$node" || { down; die "slurmd did not start (see $dir/log/slurmd.log)"; }
  if ! wait_until 30 node_idle; then
    tail -n 20 "$dir/log/slurmctld.log" "$dir/log/slurmd.log" >&2 || true
    down
    die "the node did not become idle within 30 s"
  fi
  say "up: node $node ($cpus CPUs), partition debug, controller 127.0.0.1:$ctld_port"
  echo "export SLURM_CONF=$conf"
}

down() {
  local p d
  local -a left
  if pid_of slurmctld >/dev/null; then
    # Cancel our jobs first: job steps outlive slurmd otherwise.
    scancel --quiet --user="$(id -un)" 2>/dev/null || true
    # shellcheck disable=SC2016  # expanded by the inner bash, at each poll
    wait_until 20 bash -c '[ -z "$(squeue -h -o %i 2>/dev/null)" ]' || say "jobs still listed after 20 s"
  fi
  for d in "${daemons[@]}"; do
    p="$(pid_of "$d" || true)"
    [ -n "$p" ] || continue
    kill -TERM "$p" 2>/dev/null || true
    if ! wait_until 15 bash -c "! kill -0 $p"; then
      say "$d (pid $p) ignored SIGTERM: SIGKILL"
      kill -KILL "$p" 2>/dev/null || true
    fi
  done
  mapfile -t left < <(leftovers)
  if [ "${#left[@]}" -gt 0 ]; then
    say "stopping job processes left behind: ${left[*]}"
    kill -KILL "${left[@]}" 2>/dev/null || true
  fi
  for d in "${daemons[@]}"; do
    if p="$(pid_of "$d")"; then die "$d (pid $p) is still running"; fi
  done
  [ -z "$(leftovers)" ] || die "job steps of the cluster are still running"
  say "down (logs kept in $dir/log)"
}

status() {
  local d p all=0
  for d in munged slurmctld slurmd; do
    if p="$(pid_of "$d")"; then say "$d: pid $p"; else say "$d: not running"; all=1; fi
  done
  [ "$all" -eq 0 ] && node_idle_or_busy && return 0
  return 1
}

node_idle_or_busy() {
  local s
  s="$(sinfo -h -o %T 2>/dev/null | head -n1)"
  say "node: ${s:-unknown}"
  [ -n "$s" ]
}

case "${1:-}" in
  up) up ;;
  down) down ;;
  status) status ;;
  *) echo "usage: $0 up|down|status" >&2; exit 2 ;;
esac
