#!/bin/sh
# run_fuzz.sh BUILD SECONDS TARGET... - runs each libFuzzer target for SECONDS on a copy of its seed corpus
# (tests/fuzz/corpus/TARGET, copied into BUILD/fuzz/corpus/TARGET, which keeps what earlier runs added),
# with leak detection. Prints each target's executions; exits 1 when any target crashed, leaked, hung or
# made a sanitizer report (its log and the failing input stay in BUILD/fuzz/).
set -u
build=$1
seconds=$2
shift 2
src=$(cd "$(dirname "$0")" && pwd)
out=$build/fuzz
mkdir -p "$out"
failed=""
summary=""
for target in "$@"; do
  corpus=$out/corpus/$target
  mkdir -p "$corpus" "$out/artifacts/$target"
  cp "$src/corpus/$target"/* "$corpus"/
  log=$out/$target.log
  echo "fuzz: $target for ${seconds}s (log: $log)"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
  LSAN_OPTIONS=suppressions=$src/lsan.supp:print_suppressions=0 \
  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    "$build/bin/$target" -max_total_time="$seconds" -detect_leaks=1 -timeout=30 -print_final_stats=1 \
      -artifact_prefix="$out/artifacts/$target/" "$corpus" >"$log" 2>&1
  rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
  line="$target: ${execs:-?} executions in ${seconds}s (${rate:-?}/s)"
  if [ $rc -ne 0 ] || grep -q -E "ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:|SUMMARY: " "$log"; then
    line="$line FAILED (exit $rc)"
    failed="$failed $target"
    grep -E "property failed|ERROR:|runtime error:|SUMMARY:|Test unit written" "$log" | head -n 10
  fi
  echo "$line"
  summary="$summary$line
"
done
printf "\nfuzz summary:\n%s" "$summary"
if [ -n "$failed" ]; then
  echo "fuzz: failed:$failed"
  exit 1
fi
