#!/usr/bin/env bash
# Runs every libFuzzer target of a FOVEA_FUZZ build for SECONDS each, from
# the seed corpora (written afresh by fuzz_make_seeds) plus what earlier runs
# found (kept in DIR/fuzz/corpus), then prints one line per target: runs,
# exec/s, coverage (edges) and features. A crash, leak, timeout or failed
# fuzz check stops that target, keeps its input in DIR/fuzz/crashes/ and
# makes the script exit 1. FUZZ_SEED=N fixes libFuzzer's random seed (CI).
# Usage: scripts/fuzz.sh DIR SECONDS [TARGET...]
set -uo pipefail
dir=$1 secs=$2; shift 2
cd "$(dirname "$0")/.."
bin=$dir/fuzz/bin
seeds=$dir/fuzz/seeds corpus=$dir/fuzz/corpus crashes=$dir/fuzz/crashes logs=$dir/fuzz/logs
rm -rf "$seeds"
mkdir -p "$corpus" "$crashes" "$logs"
"$bin/fuzz_make_seeds" . "$seeds" > /dev/null || { echo "fuzz: seed generation failed" >&2; exit 1; }
if [ -x "$bin/fuzz_make_segment_seed" ]; then
  "$bin/fuzz_make_segment_seed" "$seeds/segment" || { echo "fuzz: segment seed failed" >&2; exit 1; }
fi
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for f in "$bin"/fuzz_*; do
    n=${f##*/fuzz_}; case $n in make_seeds|make_segment_seed) ;; *) targets+=("$n") ;; esac
  done
fi
failed=0 passed=0 nfailed=0
printf '%-16s %9s %8s %7s %7s  %s\n' target runs exec/s cov ft result
for t in "${targets[@]}"; do
  mkdir -p "$corpus/$t" "$seeds/$t"
  log=$logs/$t.log
  # -timeout: one input taking 10 s is a hang; -rss_limit_mb: one using 2 GB a leak or a blow-up.
  max_len=8192; [ "$t" = segment ] && max_len=65536
  "$bin/fuzz_$t" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -max_len=$max_len \
      ${FUZZ_SEED:+-seed=$FUZZ_SEED} -print_final_stats=1 -artifact_prefix="$crashes/$t-" "$corpus/$t" "$seeds/$t" > "$log" 2>&1
  rc=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  eps=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  cov=$(grep -oE 'cov: [0-9]+' "$log" | tail -1 | cut -d' ' -f2)
  ft=$(grep -oE 'ft: [0-9]+' "$log" | tail -1 | cut -d' ' -f2)
  res=ok
  if [ $rc -eq 0 ]; then passed=$((passed + 1)); else nfailed=$((nfailed + 1)); fi
  if [ $rc -ne 0 ]; then
    res="FOUND (rc $rc): $(grep -m1 -E 'ERROR:|fuzz check failed|runtime error|Test unit written' "$log" | cut -c1-120)"
    failed=1
  fi
  printf '%-16s %9s %8s %7s %7s  %s\n' "$t" "${runs:--}" "${eps:--}" "${cov:--}" "${ft:--}" "$res"
done
echo "fuzz: $passed passed, $nfailed failed"
[ $failed -eq 0 ] || echo "fuzz: inputs that failed are in $crashes, logs in $logs" >&2
exit $failed
