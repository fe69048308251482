#!/usr/bin/env bash
# Installs what building and testing avhmm needs on Debian bookworm, and nothing when it is
# all there already (one dpkg query and one file comparison: well under a second).
#   tools/setup.sh            Debian packages + npm ci
# Needs root (or sudo) only when something is missing.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  g++ cmake ninja-build pkg-config make ca-certificates
  libgtest-dev libeigen3-dev nlohmann-json3-dev libcli11-dev
  libsndfile1-dev libsoxr-dev libespeak-ng-dev espeak-ng sox
  emscripten chromium python3-numpy python3-matplotlib
  clang-14 libclang-rt-14-dev
  python3-scipy python3-sklearn python3-pomegranate
  libopencv-core-dev libopencv-imgproc-dev libopencv-videoio-dev ffmpeg
)
command -v node >/dev/null 2>&1 || packages+=(nodejs)
command -v npm >/dev/null 2>&1 || packages+=(npm)

missing=()
while read -r name status; do
  [ "$status" = "installed" ] || missing+=("$name")
done < <(for p in "${packages[@]}"; do
  printf '%s %s\n' "$p" "$(dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null || echo absent)"
done)

if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup: installing Debian packages: ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# npm ci only when the lock file changed since the last install (npm writes its own copy).
if [ ! -f node_modules/.package-lock.json ] || [ package-lock.json -nt node_modules/.package-lock.json ]; then
  echo "setup: npm ci"
  npm ci --no-audit --no-fund
fi
