#!/usr/bin/env bash
# Configures and builds the fuzz project (tests/fuzz, clang + sanitizers) in BUILD_DIR,
# writes the seed corpus, then fuzzes the model loader for SECONDS (default 60).
#   tests/fuzz/run_model_loader_fuzz.sh build/native/fuzz 600     # a longer run
# Extra arguments go to libFuzzer (e.g. -runs=100000, -jobs=2). Inputs found interesting
# accumulate in BUILD_DIR/corpus; a crash is saved as BUILD_DIR/artifacts/crash-* and
# reproduced with: BUILD_DIR/model_loader_fuzz BUILD_DIR/artifacts/crash-…
set -euo pipefail
src="$(cd "$(dirname "$0")" && pwd)"
build="${1:?usage: run_model_loader_fuzz.sh BUILD_DIR [SECONDS] [libFuzzer args…]}"
seconds="${2:-60}"
shift $(( $# >= 2 ? 2 : 1 ))

clang="$(command -v clang++-14 || command -v clang++ || true)"
if [ -z "$clang" ]; then
  echo "run_model_loader_fuzz: clang++ not found (tools/setup.sh installs clang and libclang-rt-14-dev)" >&2
  exit 1
fi
mkdir -p "$build"
# One build at a time in this folder (ctest and a developer may both start one).
exec 9>"$build/.lock"
flock 9
if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$src" -B "$build" -G Ninja -DCMAKE_CXX_COMPILER="$clang" -DCMAKE_BUILD_TYPE= >/dev/null
fi
cmake --build "$build"

rm -rf "$build/seeds"
mkdir -p "$build/seeds" "$build/corpus" "$build/artifacts"
"$build/model_seed_corpus" "$build/seeds"
"$build/model_loader_fuzz" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
  -dict="$src/model.dict" -artifact_prefix="$build/artifacts/" "$@" "$build/corpus" "$build/seeds"
