#!/usr/bin/env bash
# Crash soak of artslam-server (issue 7, measured targets): kill -9 the server KILLS times while
# `artslam upload` streams a drive; the client retries until the restarted server answers and resumes what it
# lacks. Checks that no acknowledged scan is lost (the committed count never goes down across a kill) and that
# the final trajectory equals an uninterrupted run's (sequential mode: sessions are processed in scan order).
#   tools/server_soak.sh DRIVE [KILLS] [BUILD_DIR]      (GAP_MIN, GAP_SPREAD: seconds between kills, 0.2 + 0.4 random)
set -euo pipefail

DRIVE="$1"
KILLS="${2:-10}"
BUILD="${3:-build}"
SERVER="$BUILD/server/artslam-server"
CLI="$BUILD/tools/artslam"
WORK="$(mktemp -d /tmp/artslam_soak.XXXXXX)"
PORT=$((20000 + RANDOM % 20000))
URL="http://127.0.0.1:$PORT"
export ARTSLAM_TOKEN="soak-token-123456"
printf 'run:\n  threaded: false\n' > "$WORK/sequential.yaml"
SERVER_PID=""

start_server() {  # $1: store
  "$SERVER" --port "$PORT" --store "$1" >> "$WORK/server.out" 2>> "$WORK/server.log" &
  SERVER_PID=$!
  for _ in $(seq 200); do
    curl -sf "$URL/healthz" > /dev/null 2>&1 && return 0
    sleep 0.05
  done
  echo "server did not come up" >&2
  exit 1
}
stop_server() {
  kill -TERM "$SERVER_PID"
  wait "$SERVER_PID" || true
}
received() {
  curl -sf -H "Authorization: Bearer $ARTSLAM_TOKEN" "$URL/v1/maps/soak/sessions/drive" |
    sed -n 's/.*"scans_received":\([0-9]*\).*/\1/p'
}
state() {
  curl -sf -H "Authorization: Bearer $ARTSLAM_TOKEN" "$URL/v1/maps/soak/sessions/drive" |
    sed -n 's/.*"state":"\([a-z]*\)".*/\1/p'
}

echo "== reference: an uninterrupted upload, sequential processing ($WORK)"
start_server "$WORK/reference.db"
t0=$(date +%s.%N)
"$CLI" upload "$DRIVE" --server "$URL" --map soak --session drive -c "$WORK/sequential.yaml" --wait > /dev/null 2> "$WORK/ref_upload.log"
t1=$(date +%s.%N)
"$CLI" download --server "$URL" --map soak --session drive --what trajectory --format kitti -o "$WORK/reference.txt" > /dev/null
stop_server
echo "   uninterrupted: $(echo "$t1 - $t0" | bc) s upload + mapping"

echo "== soak: $KILLS kill -9 during the upload and the mapping"
start_server "$WORK/soak.db"
"$CLI" upload "$DRIVE" --server "$URL" --map soak --session drive -c "$WORK/sequential.yaml" --wait \
  --retry-budget 120 > "$WORK/soak_upload.out" 2> "$WORK/soak_upload.log" &
CLIENT_PID=$!
lost=0
for k in $(seq "$KILLS"); do
  sleep "$(awk -v r=$RANDOM -v a="${GAP_MIN:-0.2}" -v b="${GAP_SPREAD:-0.4}" 'BEGIN { printf "%.2f", a + b * r / 32767 }')"
  before=$(received || echo 0)
  kill -9 "$SERVER_PID"
  wait "$SERVER_PID" 2> /dev/null || true
  start_server "$WORK/soak.db"
  after=$(received || echo 0)
  [ "${after:-0}" -lt "${before:-0}" ] && lost=$((lost + before - after))
  echo "   kill $k: acknowledged before $before, after restart $after, state $(state)"
done
wait "$CLIENT_PID"
echo "   client exit $? ; $(grep -c retrying "$WORK/soak_upload.log" || true) retries"
"$CLI" download --server "$URL" --map soak --session drive --what trajectory --format kitti -o "$WORK/soak.txt" > /dev/null
stop_server
echo "== acknowledged scans lost: $lost"
echo "== trajectory against the uninterrupted run (translation, metres):"
paste -d' ' "$WORK/reference.txt" "$WORK/soak.txt" | awk '
  { d = sqrt(($4-$16)^2 + ($8-$20)^2 + ($12-$24)^2); if (d > max) max = d; n++ }
  END { printf "   %d poses, max difference %.6f m\n", n, max }'
echo "   (files in $WORK)"
