#!/usr/bin/env bash
# A throwaway PostgreSQL 15 + PostGIS for the tests (issue 16): `start DIR PORT` makes a cluster in DIR, serves
# it on a Unix socket in DIR only (no TCP), and creates the database `artslam` with PostGIS; `stop DIR` stops
# it and removes DIR. The cluster trusts local connections and runs with fsync off: it lives for one test
# run, and the tests kill artslam processes, not the machine (`start DIR PORT durable` keeps fsync on, as a
# real deployment has it: for benchmarks). Run as root, the server runs as `postgres` (initdb refuses root).
set -euo pipefail
cmd=${1:?start|stop}
dir=${2:?DIR}
port=${3:-5432}
sync_flags="-c fsync=off -c full_page_writes=off"
[[ ${4:-} == durable ]] && sync_flags=""

bindir=/usr/lib/postgresql/15/bin
[[ -x $bindir/initdb ]] || bindir=$(pg_config --bindir 2>/dev/null || true)
if [[ ! -x $bindir/initdb ]]; then
  echo "test_server.sh: no PostgreSQL 15 server (install postgresql-15 postgresql-15-postgis-3: tools/setup.sh)" >&2
  exit 1
fi
as_owner() {
  if [[ $(id -u) == 0 ]]; then runuser -u postgres -- "$@"; else "$@"; fi
}

stop() {
  if [[ -f $dir/data/postmaster.pid ]]; then as_owner "$bindir/pg_ctl" -D "$dir/data" stop -m immediate -w >/dev/null 2>&1 || true; fi
  rm -rf "$dir"
}

case $cmd in
  start)
    stop  # a cluster a killed run left behind
    mkdir -p "$dir"
    [[ $(id -u) == 0 ]] && chown postgres: "$dir"
    as_owner "$bindir/initdb" -D "$dir/data" -U artslam --auth=trust -E UTF8 --no-sync >"$dir/initdb.log" 2>&1 ||
      { cat "$dir/initdb.log" >&2; exit 1; }
    if ! as_owner "$bindir/pg_ctl" -D "$dir/data" -l "$dir/server.log" -w -t 60 start \
        -o "-k $dir -p $port -c listen_addresses='' $sync_flags -c max_connections=200" >/dev/null; then
      cat "$dir/server.log" >&2
      exit 1
    fi
    psql=("$bindir/psql" -X -q -v ON_ERROR_STOP=1 -h "$dir" -p "$port" -U artslam)
    "${psql[@]}" -d postgres -c "CREATE DATABASE artslam"
    "${psql[@]}" -d artslam -c "CREATE EXTENSION postgis"
    echo "postgresql://artslam@/artslam?host=$dir&port=$port"
    ;;
  stop) stop ;;
  *) echo "usage: test_server.sh start|stop DIR [PORT]" >&2; exit 2 ;;
esac
