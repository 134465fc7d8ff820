#!/usr/bin/env bash
# The project's two entry points (README quick start):
#   tools/dev.sh demo   set up, build, install, and run the main job end to end
#   tools/dev.sh test   set up, build, and run the whole test suite
# Environment: BUILD_DIR (default build), JOBS (default 2), PREFIX (default install).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
PREFIX="${PREFIX:-$ROOT/install}"
JOBS="${JOBS:-2}"
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$ROOT}"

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
  serve_demo "$drive"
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

# The libFuzzer harnesses (tests/fuzz), built with clang in a build of their own, each run for
# FUZZ_SECONDS (default 20) on its seeds; tools/fuzz.sh runs them longer.
fuzz_tests() {
  local dir="${FUZZ_BUILD_DIR:-$ROOT/build-fuzz}"
  cmake -S "$ROOT" -B "$dir" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ -DARTSLAM_FUZZ=ON \
    -DARTSLAM_FUZZ_SECONDS="${FUZZ_SECONDS:-20}" >/dev/null
  cmake --build "$dir" -j "$JOBS"
  local log="$dir/fuzz.log" status=0
  ctest --test-dir "$dir" -j "$JOBS" -V -L fuzz > "$log" 2>&1 || status=$?
  grep -E "^[0-9]+: (#[0-9]+ +DONE|stat::number_of_executed_units)|tests passed|\*\*\*Failed" "$log" || true
  if [ "$status" -ne 0 ]; then
    grep -E "the harness failed|ERROR|SUMMARY" "$log" | head -40
    echo "a fuzz harness failed; see $log" >&2
    return 1
  fi
}

run_tests() {
  setup
  build -DARTSLAM_REQUIRE_BROWSER_TESTS=ON
  ctest --test-dir "$BUILD_DIR" -j "$JOBS" --output-on-failure --timeout 900
  fuzz_tests
}

case "${1:-}" in
  demo) demo ;;
  test) run_tests ;;
  fuzz) setup; fuzz_tests ;;
  *) echo "usage: tools/dev.sh demo|test" >&2; exit 2 ;;
esac
