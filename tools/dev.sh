#!/usr/bin/env bash
# The project's two entry points (README quick start):
#   tools/dev.sh demo   set up, build, install, and run the main job end to end
#   tools/dev.sh test   set up, build, and run the whole test suite (then again in the ASan+UBSan build, with
#                       the fuzz harnesses)
#   tools/dev.sh asan   the suite and the fuzz harnesses in the ASan + UBSan build only
#   tools/dev.sh tsan   the core and server tests in the TSan build only
# Environment: BUILD_DIR (default build), JOBS (default 2), PREFIX (default install).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
PREFIX="${PREFIX:-$ROOT/install}"
JOBS="${JOBS:-2}"
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$ROOT}"
# The sanitizer builds carry line tables; without this ccache hashes the build folder into them, so a clone in
# another folder (CI) would recompile everything.
export CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-1}"

setup() { bash "$ROOT/tools/setup.sh"; }

build() {
  cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX="$PREFIX" "$@" >/dev/null
  cmake --build "$BUILD_DIR" -j "$JOBS"
}

demo() {
  setup
  build
  cmake --install "$BUILD_DIR" >/dev/null
  local artslam="$PREFIX/bin/artslam"
  echo "== artslam $("$artslam" --version | cut -d' ' -f2-) installed in $PREFIX"
  echo "== artslam info on the shipped HDL-32E scan pair"
  "$artslam" info "$ROOT/tests/fixtures/hdl32_pair"
  "$artslam" info "$ROOT/tests/fixtures/hdl32_pair" --json > "$BUILD_DIR/demo_info.json"
  local drive="$BUILD_DIR/demo/sim_loop"
  echo "== artslam sim: a 300-frame loop drive through a procedural town -> $drive"
  rm -rf "$drive"
  "$artslam" sim --scenario loop --frames 300 --seed 1 -o "$drive"
  "$artslam" info "$drive"
  echo "== town picture: $drive/groundtruth/town.svg"
  local run="$BUILD_DIR/demo/run_loop"
  echo "== artslam run: ART-SLAM (front end, loops, GPS/IMU pose graph) on the drive, evaluated -> $run"
  "$artslam" run "$drive" -o "$run"
  echo "== trajectories: $run/poses_kitti.txt, poses_map_kitti.txt (ENU), trajectory.geojson; report: $run/report.json"
  echo "   maps: $run/map.pcd, map_utm.pcd (+ .json sidecar), map_ecef.pcd, map.ply, map.bt (OctoMap)"
  echo "   plots: $run/trajectory.svg, $run/error_over_distance.svg"
  local store="$BUILD_DIR/demo/maps.db"
  rm -f "$store" "$store-wal" "$store-shm"
  echo "== artslam run --store: the same drive into the SQLite map store, processed and resumable -> $store"
  "$artslam" run "$drive" --store "$store" --map demo -o "$BUILD_DIR/demo/run_store"
  echo "== artslam export: a 100 m region of the map in UTM from the store"
  "$artslam" export --store "$store" --map demo --format pcd --crs utm --bbox -50,-50,50,50 --voxel 0.2 \
    -o "$BUILD_DIR/demo/region_utm.pcd"
  town_demo
  serve_demo "$drive"
  cluster_demo "$drive"
}

# Many drives, one map (docs/multi-session.md): two drives through one town, the second another route without
# GPS and with parked cars moved, into one map of a store; the second is placed in the first's map.
town_demo() {
  local artslam="$PREFIX/bin/artslam" out="$BUILD_DIR/demo/town"
  rm -rf "$out" && mkdir -p "$out"
  echo "== many drives, one map: two simulated drives of one town (the second without GPS) -> $out/town.db"
  "$artslam" sim --town-seed 5 --town-block 40 --route-variant 0 --frames 120 --length 120 --seed 1 -o "$out/drive_gps"
  "$artslam" sim --town-seed 5 --town-block 40 --route-variant 6 --frames 120 --length 120 --seed 2 --scene-seed 11 \
    --no-gps -o "$out/drive_no_gps"
  for d in drive_gps drive_no_gps; do
    "$artslam" run "$out/$d" -c "$PREFIX/share/artslam/configs/sim.yaml" --store "$out/town.db" --map town -o "$out/run_$d"
  done
  grep -q '"method": "lidar"' "$out/run_drive_no_gps/report.json" \
    || { echo "town demo: the drive without GPS was not placed in the map" >&2; return 1; }
  # Its joining refined the map (the map-level graph): its trajectory, refined with the first's, is at version 1.
  grep -Eq '"trajectory_version": [1-9]' "$out/run_drive_no_gps/report.json" \
    || { echo "town demo: the map-level optimisation did not run" >&2; return 1; }
  echo "   placement, loops across sessions and the map-level optimisation: $out/run_drive_no_gps/report.json"
}

# The map server: a throwaway artslam-server on a free loopback port with its own store and token, the
# drive uploaded with the client, mapped, downloaded as a georeferenced map and trajectory, scored, stopped.
serve_demo() {
  local drive="$1" out="$BUILD_DIR/demo/server"
  rm -rf "$out"
  mkdir -p "$out"
  export ARTSLAM_TOKEN="demo-$RANDOM$RANDOM$RANDOM"
  "$PREFIX/bin/artslam-server" -c "$PREFIX/share/artslam/configs/server.yaml" --port 0 --store "$out/maps.db" \
    > "$out/server.out" 2> "$out/server.log" &
  local pid=$!
  trap 'kill -TERM '"$pid"' 2> /dev/null || true' EXIT
  local url=""
  for _ in $(seq 100); do
    url="$(sed -n 's/^listening on //p' "$out/server.out")"
    [ -n "$url" ] && break
    sleep 0.1
  done
  [ -n "$url" ] || { echo "artslam-server did not start; see $out/server.log" >&2; exit 1; }
  echo "== artslam-server: $url, store $out/maps.db (log: $out/server.log)"
  local artslam="$PREFIX/bin/artslam"
  echo "== artslam upload: the drive into map 'town', mapped as it arrives, waiting for the map"
  "$artslam" upload "$drive" --server "$url" --map town --session loop --wait
  "$artslam" status --server "$url" --map town
  "$artslam" download --server "$url" --map town --session loop --what trajectory --format kitti -o "$out/trajectory_kitti.txt"
  "$artslam" download --server "$url" --map town --session loop --what trajectory --format geojson -o "$out/trajectory.geojson"
  "$artslam" download --server "$url" --map town --what map --format pcd --crs utm -o "$out/map_utm.pcd"
  "$artslam" download --server "$url" --map town --what map --format ply --crs ecef -o "$out/map_ecef.ply"
  echo "== the web viewer (served at $url/): a picture of the map in headless Chromium -> $out/viewer.png"
  node "$ROOT/tools/web/viewer_shot.mjs" --url "$url" --map town --session loop --web-dir "$ROOT/server/web" \
    -o "$out/viewer.png"
  echo "== accuracy of the server's trajectory against the drive's truth (ENU)"
  "$artslam" eval --gt "$drive/groundtruth/poses_lidar_enu_kitti.txt" --est "$out/trajectory_kitti.txt" --align se3 \
    --json "$out/eval.json"
  echo "== downloads: $out/map_utm.pcd (+ .json: UTM zone, offset), map_ecef.ply, trajectory_kitti.txt, trajectory.geojson"
  kill -TERM "$pid"
  wait "$pid"
  trap - EXIT
  echo "== artslam-server stopped"
}

# Several servers on one PostgreSQL (issue 16, docs/deployment.md): a throwaway PostgreSQL 15 + PostGIS, the
# SQLite store of serve_demo copied into it, two artslam-server processes on it, the first 100 scans of the drive
# uploaded to one and its status and trajectory read from the other, the store copied back into a file.
cluster_demo() {
  local drive="$1" out="$BUILD_DIR/demo/cluster" pg="/tmp/artslam-demo-pg-$$"
  rm -rf "$out"
  mkdir -p "$out"
  local artslam="$PREFIX/bin/artslam"
  local store
  store="$("$ROOT/tools/postgres/test_server.sh" start "$pg" 5432 durable)"
  trap '"$ROOT/tools/postgres/test_server.sh" stop "'"$pg"'"' EXIT
  echo "== PostgreSQL 15 + PostGIS at $store"
  "$artslam" copy-store "$BUILD_DIR/demo/server/maps.db" "$store"
  local pids=() urls=()
  for name in a b; do
    "$PREFIX/bin/artslam-server" --port 0 --store "$store" --instance "$name" --products-dir "$out/products-$name"       > "$out/$name.out" 2> "$out/$name.log" &
    pids+=($!)
    local url=""
    for _ in $(seq 100); do
      url="$(sed -n 's/^listening on //p' "$out/$name.out")"
      [ -n "$url" ] && break
      sleep 0.1
    done
    [ -n "$url" ] || { echo "artslam-server $name did not start; see $out/$name.log" >&2; exit 1; }
    urls+=("$url")
  done
  trap 'kill -TERM '"${pids[*]}"' 2> /dev/null || true; "$ROOT/tools/postgres/test_server.sh" stop "'"$pg"'"' EXIT
  echo "== artslam-server a: ${urls[0]}, b: ${urls[1]}, one store"
  "$artslam" upload "$drive" --server "${urls[0]}" --map town --session loop-pg --frames 100 --wait
  echo "== the same session seen from b"
  "$artslam" status --server "${urls[1]}" --map town
  "$artslam" download --server "${urls[1]}" --map town --session loop-pg --what trajectory --format kitti     -o "$out/trajectory_kitti.txt"
  kill -TERM "${pids[@]}"
  wait "${pids[@]}"
  "$artslam" copy-store "$store" "$out/copy.db"
  "$ROOT/tools/postgres/test_server.sh" stop "$pg"
  trap - EXIT
  echo "== PostgreSQL store copied back to $out/copy.db; servers and database stopped"
}

# The sanitizer build (issue 14): clang, everything instrumented with ASan + UBSan (a finding fails the test that
# met it; leaks too). The whole suite runs in it but the browser test (run in the main build), then each
# libFuzzer harness (tests/fuzz) for FUZZ_SECONDS (default 20); tools/fuzz.sh runs them longer.
sanitizer_build() {
  local dir="$1"; shift
  cmake -S "$ROOT" -B "$dir" -DCMAKE_BUILD_TYPE=Release -DARTSLAM_BUILD_BENCHMARKS=OFF "$@" >/dev/null
  cmake --build "$dir" -j "$JOBS"
}

# Long accuracy tests (ten times their Release time under ASan) whose paths the shorter sim and server tests
# take too: they run in the Release build only. DeskewSim's bars are measured on gcc's Release build.
ASAN_SKIP='^(SessionProcessorSim\.OfflineAndStoreGiveTheSameTrajectoryAndLoopsWhateverTheGpsOrder|FrontEndSim\.LoopDriveMeetsAccuracyBoundThreadedAndSequential|DeskewSim\..*)$'

asan_tests() {
  local dir="${FUZZ_BUILD_DIR:-$ROOT/build-fuzz}"
  sanitizer_build "$dir" -DCMAKE_CXX_COMPILER=clang++ -DARTSLAM_FUZZ=ON -DARTSLAM_FUZZ_SECONDS="${FUZZ_SECONDS:-20}"
  echo "== the test suite under ASan + UBSan ($dir)"
  ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:detect_stack_use_after_return=0" \
  LSAN_OPTIONS="suppressions=$ROOT/tests/sanitizers/lsan.supp:print_suppressions=0" \
  UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
    ctest --test-dir "$dir" -j "$JOBS" --output-on-failure --timeout 1800 -LE "fuzz|browser" -E "$ASAN_SKIP"
  echo "== the fuzz harnesses, ${FUZZ_SECONDS:-20} s each"
  local log="$dir/fuzz.log" status=0
  ctest --test-dir "$dir" -j "$JOBS" -V -L fuzz > "$log" 2>&1 || status=$?
  grep -E "^[0-9]+: (#[0-9]+ +DONE|stat::number_of_executed_units)|tests passed|\*\*\*Failed" "$log" || true
  if [ "$status" -ne 0 ]; then
    grep -E "the harness failed|ERROR|SUMMARY" "$log" | head -40
    echo "a fuzz harness failed; see $log" >&2
    return 1
  fi
}

# A ThreadSanitizer build (issue 14): the core tests (the pipeline's threads) and the server's tests (in-process
# and as processes). TBB runs on one thread there (tests/sanitizers/serial_tbb.cpp); child-process deadlines are
# scaled (ARTSLAM_TEST_SLOWDOWN).
tsan_tests() {
  local dir="${TSAN_BUILD_DIR:-$ROOT/build-tsan}"
  cmake -S "$ROOT" -B "$dir" -DCMAKE_BUILD_TYPE=Release -DARTSLAM_BUILD_BENCHMARKS=OFF -DARTSLAM_TSAN=ON >/dev/null
  # The options before the build: listing a test program's tests (gtest discovery, at link time) runs it too.
  export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$ROOT/tests/sanitizers/tsan.supp"
  cmake --build "$dir" -j "$JOBS" --target artslam_server_tests artslam_core_tests artslam artslam-server
  echo "== the core and server tests under TSan ($dir)"
  ctest --test-dir "$dir" -j "$JOBS" --output-on-failure --timeout 3600 -L '^(core|server)$' -LE browser
}

run_tests() {
  setup
  build -DARTSLAM_REQUIRE_BROWSER_TESTS=ON
  ctest --test-dir "$BUILD_DIR" -j "$JOBS" --output-on-failure --timeout 900
  asan_tests
}

case "${1:-}" in
  demo) demo ;;
  test) run_tests ;;
  asan) setup; asan_tests ;;
  tsan) setup; tsan_tests ;;
  *) echo "usage: tools/dev.sh demo|test|asan|tsan" >&2; exit 2 ;;
esac
