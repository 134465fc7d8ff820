#!/usr/bin/env bash
# Installs exactly the Debian 12 packages the project needs that are missing; does nothing when all
# are present. Needs root (or sudo) only when something must be installed.
set -euo pipefail

PACKAGES=(
  build-essential cmake git pkg-config ccache
  libpcl-dev liboctomap-dev libeigen3-dev libceres-dev libsqlite3-dev sqlite3 libgeographiclib-dev
  libgtest-dev libgmock-dev libcpp-httplib-dev libmicrohttpd-dev nlohmann-json3-dev libyaml-cpp-dev libnanoflann-dev
  libtbb-dev libcli11-dev libbenchmark-dev
  clang libclang-rt-14-dev
  chromium chromium-driver
  # ROS 1 bags (issue 15): Debian's rosbag storage library and message headers; the Python writer for the tests.
  librosbag-storage-dev libsensor-msgs-dev libgeometry-msgs-dev libtf2-msgs-dev
  python3-rosbag python3-sensor-msgs python3-geometry-msgs python3-tf2-msgs
  # ROS 2 bags: MCAP chunk and rosbag2 message compression, chunk CRCs.
  libzstd-dev liblz4-dev zlib1g-dev
  # The PostgreSQL store (issue 16): libpq for the build; the server and PostGIS for the tests' throwaway server.
  libpq-dev postgresql-15 postgresql-15-postgis-3 postgresql-client-15
)
# The web viewer is built with Node.js and npm (server/web/package.json). A machine that has them already
# (NodeSource's nodejs bundles npm and conflicts with Debian's npm package) keeps its own.
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  PACKAGES+=(nodejs npm)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "setup: missing packages (${missing[*]}) and not root; run as root or install sudo" >&2
    exit 1
  fi
fi
echo "setup: installing ${#missing[@]} missing packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
# Package lists may be missing or stale on a fresh machine.
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
