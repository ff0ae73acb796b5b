#!/bin/bash
# The README's Slurm array, for real: a single-node Slurm cluster (Debian's slurm-wlm and munge,
# every file of it in a temporary folder) runs a 20-row batch as a 4-shard array job, and
# `footholds batch --merge` combines the shards into one summary.csv and index.html, which must
# be the unsharded batch's (the time_ms column aside: a timing). The daemons this test started
# are stopped by their PIDs whatever the outcome.
#   slurm_array_test.sh FOOTHOLDS_BINARY REAL_DATA_DIR
# Exit 0 pass, 1 fail, 77 skip (no Slurm or munge installed, or not root: slurmd runs jobs as
# their users and needs root).
set -u
bin=$1
real=$2

for tool in munged slurmctld slurmd sbatch scontrol; do
  if ! command -v "$tool" > /dev/null; then
    echo "SKIP: $tool not installed (Debian: apt-get install slurm-wlm munge)"
    exit 77
  fi
done
if [ "$(id -u)" != 0 ]; then
  echo "SKIP: a single-node Slurm cluster needs root (slurmd)"
  exit 77
fi

w=$(mktemp -d /tmp/footholds_slurm_XXXXXX)
pids=()
stop() {
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null; done
  for p in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2> /dev/null || break; sleep 0.1; done
    kill -9 "$p" 2> /dev/null
  done
  rm -rf "$w"
}
trap stop EXIT
fail() {
  echo "FAIL: $*"
  for f in "$w"/*.log; do [ -f "$f" ] && { echo "--- $f"; tail -n 20 "$f"; }; done
  exit 1
}

# Two free TCP ports for slurmctld and slurmd.
port() {
  local p
  for _ in $(seq 100); do
    p=$((20000 + RANDOM % 20000))
    if ! (exec 3<> "/dev/tcp/127.0.0.1/$p") 2> /dev/null; then echo "$p"; return; fi
  done
  echo 0
}
ctld_port=$(port)
d_port=$(port)
while [ "$d_port" = "$ctld_port" ]; do d_port=$(port); done
host=$(hostname -s)

# munge: its own key, socket and files.
mkdir -p "$w/munge" "$w/state" "$w/spool"
chmod 711 "$w/munge"
head -c 1024 /dev/urandom > "$w/munge/munge.key"
chmod 400 "$w/munge/munge.key"
munged --force --foreground --key-file="$w/munge/munge.key" --socket="$w/munge/socket" \
  --pid-file="$w/munge/pid" --log-file="$w/munge.log" --seed-file="$w/munge/seed" \
  > "$w/munged.out.log" 2>&1 &
pids+=($!)
for _ in $(seq 50); do [ -S "$w/munge/socket" ] && break; sleep 0.1; done
[ -S "$w/munge/socket" ] || fail "munged did not start"

cat > "$w/slurm.conf" << EOF
ClusterName=footholds
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
AuthType=auth/munge
AuthInfo=socket=$w/munge/socket
CredType=cred/munge
StateSaveLocation=$w/state
SlurmdSpoolDir=$w/spool
SlurmctldPidFile=$w/slurmctld.pid
SlurmdPidFile=$w/slurmd.pid
SlurmctldLogFile=$w/slurmctld.log
SlurmdLogFile=$w/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
SchedulerParameters=sched_interval=1
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$w/slurm.conf"
slurmctld -D -f "$w/slurm.conf" > "$w/slurmctld.out.log" 2>&1 &
pids+=($!)
slurmd -D -f "$w/slurm.conf" > "$w/slurmd.out.log" 2>&1 &
pids+=($!)
up=
for _ in $(seq 150); do
  if scontrol show node "$host" 2> /dev/null | grep -q "State=IDLE"; then up=1; break; fi
  sleep 0.2
done
[ -n "$up" ] || fail "the Slurm node did not come up"

# 20 rows: 18 good runs of a real cloud at several CoM positions, 2 that fail.
m="$w/manifest.csv"
echo "name,cloud,com_x,com_y,com_z,vel_x,vel_y,vel_z,origin_x,origin_y,origin_z" > "$m"
for i in $(seq 0 19); do
  x=$(awk -v i="$i" 'BEGIN { printf "%.2f", 1.2 + 0.05 * i }')
  if [ "$i" = 7 ] || [ "$i" = 13 ]; then
    echo "row$i,$w/missing$i.pcd,$x,0.85,1.5,1.2,0,0,,," >> "$m"
  else
    echo "row$i,$real/ori_entrance_stairs_06.pcd,$x,0.85,1.5,1.2,0,0,-0.029,-0.006,0.988" >> "$m"
  fi
done

# The README's array script, 4 shards (a shard with a failed run exits 4: still a result).
cat > "$w/array.sh" << EOF
#!/bin/bash
#SBATCH --output=$w/job-%a.log
"$bin" batch "$m" --out "$w/out" --jobs 1 --shard "\$SLURM_ARRAY_TASK_ID/\$SLURM_ARRAY_TASK_COUNT" -q
code=\$?
echo "task \$SLURM_ARRAY_TASK_ID of \$SLURM_ARRAY_TASK_COUNT exit \$code"
[ \$code = 0 ] || [ \$code = 4 ]
EOF
timeout 300 sbatch --wait --array=0-3 "$w/array.sh" > "$w/sbatch.log" 2>&1 ||
  fail "the array job failed: $(cat "$w/sbatch.log")"
for k in 0 1 2 3; do
  grep -q "task $k of 4 exit [04]" "$w/job-$k.log" 2> /dev/null || fail "task $k did not run"
  [ -f "$w/out/summary-$k-of-4.csv" ] || fail "no summary of shard $k"
done

"$bin" batch "$m" --out "$w/out" --merge -q
[ $? = 4 ] || fail "--merge did not exit 4 (2 runs failed)"
"$bin" batch "$m" --out "$w/whole" -q
[ $? = 4 ] || fail "the unsharded batch did not exit 4"

cut -d, -f1-5,7- "$w/out/summary.csv" > "$w/merged.csv"
cut -d, -f1-5,7- "$w/whole/summary.csv" > "$w/whole.csv"
cmp -s "$w/merged.csv" "$w/whole.csv" || fail "summary.csv differs: $(diff "$w/merged.csv" "$w/whole.csv" | head -5)"
[ "$(wc -l < "$w/merged.csv")" = 21 ] || fail "summary.csv has not 20 runs"
[ "$(grep -c ',failed,' "$w/merged.csv")" = 2 ] || fail "not 2 failed runs"
cmp -s "$w/out/index.html" "$w/whole/index.html" || fail "index.html differs"
for i in 0 5 19; do
  cmp -s "$w/out/row$i/footholds.json" "$w/whole/row$i/footholds.json" 2> /dev/null ||
    python3 - "$w/out/row$i/footholds.json" "$w/whole/row$i/footholds.json" << 'EOF' || fail "row$i differs"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for d in (a, b):
    d.pop("timings_ms", None)
sys.exit(0 if a == b else 1)
EOF
done
echo "PASS: 4 array tasks on Slurm, merged summary and index identical to the unsharded batch's"
exit 0
