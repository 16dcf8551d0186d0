#!/usr/bin/env bash
# The cluster path on a real Slurm (one node on this machine, scripts/local-slurm.sh):
#
# 1. the smoke campaign (a copy, in a temporary directory) is run locally and reported;
# 2. `cargo xtask slurm` shards it into 7 array tasks;
# 3. array task 1 alone gets a 1-minute limit and its breaks are slowed (a test hook), so its
#    samples outlast the limit: Slurm's notice stops the campaign, which saves its states, and
#    the task requeues itself and resumes its saved states (checked: it restarted, and its
#    log says both);
# 4. the submit script submits the array with an abort hook: the tasks with samples left fail
#    after one sample each, and the report job is left pending with DependencyNeverSatisfied;
# 5. the submit script is run again, with no scancel by hand: it cancels that report job,
#    submits the whole array and a new report job, which runs;
# 6. every sample file equals the local run's but for its wall and CPU times, and the report's
#    numbers equal the local report's.
#
# Needs root (to start the local Slurm; installed if missing). About 2 minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
t0=$(date +%s)

fail() {
  echo "slurm-test: FAILED: $*" >&2
  exit 1
}
say() { echo "slurm-test [$(($(date +%s) - t0)) s]: $*" >&2; }

started_slurm=0
if ! scripts/local-slurm.sh status >/dev/null 2>&1; then
  scripts/local-slurm.sh start
  started_slurm=1
fi
# The xtask binary: $BEAMFRAC_XTASK when given (.ci/run passes the one its `cargo test` built,
# which `cargo build -p xtask` would build again with other features), else built here.
if [ -n "${BEAMFRAC_XTASK:-}" ]; then
  bin=$(realpath "$BEAMFRAC_XTASK")
  [ -x "$bin" ] || fail "BEAMFRAC_XTASK=$BEAMFRAC_XTASK is not an executable"
else
  cargo build -p xtask --locked --quiet
  bin=${CARGO_TARGET_DIR:-$root/target}/debug/xtask
fi
work=$(mktemp -d /tmp/beamfrac-slurm-test.XXXXXX)
jobs=()
finish() {
  local status=$?
  for j in "${jobs[@]}"; do scancel "$j" 2>/dev/null || true; done
  if [ "$status" = 0 ]; then
    rm -rf "$work"
  else
    echo "slurm-test: files kept in $work" >&2
  fi
  if [ "$started_slurm" = 1 ]; then scripts/local-slurm.sh stop || true; fi
}
trap finish EXIT

# Waits (up to $2 s) until no record of job $1 is pending or running.
wait_gone() {
  local end=$(($(date +%s) + $2))
  while [ -n "$(squeue --noheader --jobs="$1" 2>/dev/null)" ]; do
    [ "$(date +%s)" -lt "$end" ] || fail "job $1 still queued after $2 s: $(squeue --jobs="$1")"
    sleep 2
  done
}
# A field of a job record (`scontrol show job`), e.g. JobState.
field() { scontrol show job --oneliner "$1" | tr ' ' '\n' | sed -n "s/^$2=//p" | head -n1; }
# A sample file without its wall, CPU and finishing times.
timeless() { grep -v -E '"(wall_time_s|cpu_time_s|finished_unix_s)":' "$1"; }

cp data/campaigns/smoke.toml "$work/smoke.toml"
say "local run of the smoke campaign"
"$bin" campaign "$work/smoke.toml" --out "$work/local" --quiet
"$bin" report "$work/local" --out "$work/local/report" >/dev/null

results=$work/results
"$bin" slurm "$work/smoke.toml" --shards 7 --cpus-per-task 1 --time 00:10:00 \
  --report-time 00:05:00 --signal-lead 20 --binary "$bin" --results "$results" \
  --out "$work/slurm/smoke.sbatch" >/dev/null
array_script=$work/slurm/smoke.sbatch
submit=$work/slurm/smoke.submit.sh
mkdir -p "$results/logs"

say "task 1 alone, a 1-minute limit, 300 ms per break"
limited=$(sbatch --parsable --array=1 --time=1 \
  --export=ALL,XTASK_CAMPAIGN_BREAK_DELAY_MS=300 "$array_script")
limited=${limited%%;*}
jobs+=("$limited")

wait_gone "$limited" 300
task_log=$results/logs/bf-smoke-${limited}_1.out
restarts=$(field "${limited}_1" Restarts)
state=$(field "${limited}_1" JobState)
[ "$state" = COMPLETED ] || fail "task 1 ended $state; log: $(cat "$task_log")"
[ "${restarts:-0}" -ge 1 ] || fail "task 1 was never requeued; log: $(cat "$task_log")"
grep -q "stopped by SIGTERM: saved the state of" "$task_log" || fail "no states saved: $(cat "$task_log")"
grep -q "time limit near: states saved; requeueing ${limited}_1" "$task_log" \
  || fail "no requeue in the log: $(cat "$task_log")"
grep -q "resumed from its saved state: D = " "$task_log" \
  || fail "the requeued task resumed no saved state: $(cat "$task_log")"
say "task 1 stopped at its limit, requeued $restarts time(s), completed"

say "the whole array by the submit script, each task aborted after one sample"
XTASK_CAMPAIGN_ABORT_AFTER=1 bash "$submit" >"$work/submit1.txt"
cat "$work/submit1.txt" >&2
first_array=$(sed -n 's/^campaign .*array job \([0-9]*\) .*/\1/p' "$work/submit1.txt")
stuck=$(sed -n 's/^campaign .*report job \([0-9]*\) .*/\1/p' "$work/submit1.txt")
[ -n "$first_array" ] && [ -n "$stuck" ] || fail "no job ids in: $(cat "$work/submit1.txt")"
jobs+=("$first_array" "$stuck")
wait_gone "$first_array" 120
end=$(($(date +%s) + 60))
until [ "$(squeue --noheader --jobs="$stuck" --format=%r)" = DependencyNeverSatisfied ]; do
  [ "$(date +%s)" -lt "$end" ] || fail "report job $stuck: $(squeue --jobs="$stuck" --format='%i %T %r')"
  sleep 2
done
say "report job $stuck pending with DependencyNeverSatisfied"

say "submitting again"
bash "$submit" >"$work/submit2.txt"
cat "$work/submit2.txt" >&2
grep -q "cancelled report job $stuck " "$work/submit2.txt" || fail "the stuck report job was not cancelled"
array=$(sed -n 's/^campaign .*array job \([0-9]*\) .*/\1/p' "$work/submit2.txt")
report=$(sed -n 's/^campaign .*report job \([0-9]*\) .*/\1/p' "$work/submit2.txt")
jobs+=("$array" "$report")
wait_gone "$report" 240
[ "$(field "$stuck" JobState)" = CANCELLED ] || fail "report job $stuck: $(field "$stuck" JobState)"
for j in "$array" "$report"; do
  bad=$(scontrol show job --oneliner "$j" | grep -v -c 'JobState=COMPLETED' || true)
  [ "$bad" = 0 ] || fail "job $j did not complete: $(scontrol show job --oneliner "$j" | grep -o 'JobId=[^ ]* .*JobState=[A-Z]*')"
done

say "comparing with the local run"
count=0
while IFS= read -r f; do
  [ -f "$results/$f" ] || fail "$f missing from the Slurm results"
  diff <(timeless "$work/local/$f") <(timeless "$results/$f") >&2 || fail "$f differs"
  count=$((count + 1))
done < <(cd "$work/local" && find D* -name 'sample*.json' | sort)
[ "$count" -gt 0 ] || fail "no sample files in the local run"
[ "$(cd "$results" && find D* -name 'sample*.json' | wc -l)" = "$count" ] || fail "extra sample files"
[ -z "$(cd "$results" && find D* -name '*.state' -o -name '*.claim')" ] || fail "states or claims left"
# The reports name their source directories and give the samples' mean wall and CPU times
# (the slowed, requeued task's are longer); every other number must be the same text.
columns=disorder,L,samples,planned,w,w_err,w_err_bootstrap,w_x,w_y,w_x_over_w_y,w_x_over_w_y_err
columns=$columns,breaks_mean,wall_mean_s,cpu_time_s,in_fit
[ "$(head -n1 "$results/report/report.csv")" = "$columns" ] \
  || fail "report.csv columns changed: update the comparison"
numbers() { cut -d, -f1-12,15 "$1"; }
diff <(numbers "$work/local/report/report.csv") <(numbers "$results/report/report.csv") >&2 \
  || fail "report.csv differs"
strip() { grep -v -E '"(dir|wall_time_s|wall_mean_s|cpu_time_s)":' "$1"; }
diff <(strip "$work/local/report/report.json") <(strip "$results/report/report.json") >&2 \
  || fail "report.json differs"
say "passed: $count samples identical, report equal number for number, in $(($(date +%s) - t0)) s"
