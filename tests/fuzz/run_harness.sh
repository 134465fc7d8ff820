#!/usr/bin/env bash
# run_harness.sh PROGRAM NAME SOURCE_DIR CORPUS SECONDS: replays the harness's regressions, then fuzzes for
# SECONDS from its seeds (a working corpus in CORPUS, grown across runs). Prints executions and coverage;
# fails on any crash, leak, sanitizer report or uncaught exception (the input is kept as CORPUS/crash-*).
set -uo pipefail
program="$1"; name="$2"; src="$3"; corpus="$4"; seconds="$5"
mkdir -p "$corpus" "$corpus.seed"
if [ -d "$src/regressions/$name" ] && [ -n "$(ls -A "$src/regressions/$name")" ]; then
  "$program" -runs=0 "$src/regressions/$name"/* || exit 1  # every crash found once must stay fixed
fi
[ -d "$src/corpus/$name" ] && cp "$src/corpus/$name"/* "$corpus.seed/"
"$program" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=262144 -print_final_stats=1 \
  -artifact_prefix="$corpus/" "$corpus" "$corpus.seed" > "$corpus.log" 2>&1
status=$?
grep -E "^#[0-9]+ +DONE|stat::number_of_executed_units|stat::peak_rss_mb" "$corpus.log"
if [ $status -ne 0 ]; then
  grep -E -A30 "ERROR|SUMMARY|uncaught|deadly" "$corpus.log" | head -60
  echo "$name: the harness failed (status $status); the input is in $corpus/crash-*"
fi
exit $status
