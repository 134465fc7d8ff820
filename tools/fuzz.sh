#!/usr/bin/env bash
# The long fuzz run (issue 14): every libFuzzer harness of tests/fuzz, built with clang, ASan and UBSan, for
# RUNS executions each (default 1 000 000) from its seeds and the corpus earlier runs grew, two at a time.
# Prints executions, coverage (cov: edges, ft: features), corpus size and peak RSS per harness; a crash leaves
# its input in build-fuzz/tests/fuzz/corpus/<harness>/crash-* (make it a regression: tests/fuzz/regressions/).
#   tools/fuzz.sh [RUNS]            (FUZZ_BUILD_DIR, JOBS as for tools/dev.sh)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DIR="${FUZZ_BUILD_DIR:-$ROOT/build-fuzz}"
RUNS="${1:-1000000}"
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$ROOT}"
cmake -S "$ROOT" -B "$DIR" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ -DARTSLAM_FUZZ=ON -DARTSLAM_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$DIR" -j "${JOBS:-2}"
run() {
  local name="$1" corpus="$DIR/tests/fuzz/corpus/$1"
  mkdir -p "$corpus"
  local start=$SECONDS status=0
  "$DIR/tests/fuzz/$name" -runs="$RUNS" -timeout=10 -rss_limit_mb=2048 -max_len=262144 -print_final_stats=1 \
    -artifact_prefix="$corpus/" "$corpus" "$ROOT/tests/fuzz/corpus/$name" > "$corpus.long.log" 2>&1 || status=$?
  local last execs rss
  last="$(grep -E '^#[0-9]+' "$corpus.long.log" | tail -1)"
  execs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$corpus.long.log")"
  rss="$(sed -n 's/^stat::peak_rss_mb: *//p' "$corpus.long.log")"
  printf '%-20s %s  executions %s in %d s, peak RSS %s MB, status %d\n' "$name" \
    "$(echo "$last" | grep -oE 'cov: [0-9]+ ft: [0-9]+ corp: [0-9]+/[0-9a-zA-Z]+')" "$execs" $((SECONDS - start)) "$rss" "$status"
  return $status
}
export -f run
export DIR RUNS ROOT
ls "$DIR/tests/fuzz" | grep -E '^fuzz_[a-z_]+$' | xargs -P "${JOBS:-2}" -I{} bash -c 'run {}'
