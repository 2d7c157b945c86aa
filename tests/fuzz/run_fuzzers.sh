#!/usr/bin/env bash
# Runs every libFuzzer harness of a fuzz build (tools/mpcde fuzz builds one): first over the
# committed reproducers of what fuzzing found before (tests/fuzz/regressions/HARNESS/), then
# fuzzing for an equal share of SECONDS from a corpus seeded with the replay logs' messages.
# Prints the inputs each harness tried; exits 1 if any harness found a crash, a sanitizer report,
# a broken contract, a timeout or a leak (the input is kept under BUILD/fuzz-findings/).
#   tests/fuzz/run_fuzzers.sh BUILD SECONDS
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=$1
seconds=$2
harnesses=("$build"/fuzz/fuzz_*)
share=$(( seconds / ${#harnesses[@]} ))
[ "$share" -ge 1 ] || share=1
findings=$build/fuzz-findings
mkdir -p "$findings"
failed=0
total=0
printf '%-26s %12s  %s\n' harness inputs result
for harness in "${harnesses[@]}"; do
  name=$(basename "$harness")
  short=${name#fuzz_}
  corpus=$build/fuzz-corpus/$short
  log=$build/fuzz-logs/$short.log
  rm -rf "$corpus"
  mkdir -p "$corpus" "$(dirname "$log")"
  "$harness" --write-seeds "$corpus" "$root"/tests/replay/data/*.lcmlog > /dev/null
  result=ok
  regressions=("$root/tests/fuzz/regressions/$short"/*)
  if [ -e "${regressions[0]}" ] && ! "$harness" "${regressions[@]}" > "$log.regressions" 2>&1; then
    result="failed on a committed reproducer (see $log.regressions)"
  fi
  inputs=0
  if [ "$result" = ok ]; then
    if ! "$harness" -max_total_time="$share" -timeout=20 -rss_limit_mb=2048 -print_final_stats=1 \
        -artifact_prefix="$findings/$short-" "$corpus" > "$log" 2>&1; then
      result="FOUND A FAILURE (see $log; input under $findings)"
    fi
    inputs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    inputs=${inputs:-0}
  fi
  [ "$result" = ok ] || failed=1
  total=$(( total + inputs ))
  printf '%-26s %12s  %s\n' "$name" "$inputs" "$result"
done
printf '%-26s %12s  %s\n' all "$total" "$([ $failed = 0 ] && echo 'no failure' || echo FAILED)"
exit $failed
