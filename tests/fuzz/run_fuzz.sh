#!/usr/bin/env bash
# Configures and builds the fuzz project (tests/fuzz, clang + sanitizers) in BUILD_DIR, then
# fuzzes NAME (model_loader, fap_reader, corpus_json, session_zip) for SECONDS (default 60).
#   tests/fuzz/run_fuzz.sh session_zip build/native/fuzz 600     # a longer run
# Extra arguments go to libFuzzer (e.g. -runs=1000000, -jobs=2). Seeds: model_loader's are
# written by model_seed_corpus, the others' are checked in (tests/fuzz/seeds/NAME). Inputs
# found interesting accumulate in BUILD_DIR/corpus-NAME; a crash is saved as
# BUILD_DIR/artifacts-NAME/crash-* and reproduced with: BUILD_DIR/NAME_fuzz that file.
set -euo pipefail
src="$(cd "$(dirname "$0")" && pwd)"
name="${1:?usage: run_fuzz.sh NAME BUILD_DIR [SECONDS] [libFuzzer args…]}"
build="${2:?usage: run_fuzz.sh NAME BUILD_DIR [SECONDS] [libFuzzer args…]}"
seconds="${3:-60}"
shift $(( $# >= 3 ? 3 : 2 ))

clang="$(command -v clang++-14 || command -v clang++ || true)"
if [ -z "$clang" ]; then
  echo "run_fuzz: clang++ not found (tools/setup.sh installs clang and libclang-rt-14-dev)" >&2
  exit 1
fi
mkdir -p "$build"
# One build at a time in this folder (ctest and a developer may both start one).
exec 9>"$build/.lock"
flock 9
if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$src" -B "$build" -G Ninja -DCMAKE_CXX_COMPILER="$clang" -DCMAKE_BUILD_TYPE= >/dev/null
fi
cmake --build "$build" --target "${name}_fuzz" $([ "$name" = model_loader ] && echo model_seed_corpus)
exec 9>&-

corpus="$build/corpus-$name" artifacts="$build/artifacts-$name"
[ "$name" = model_loader ] && corpus="$build/corpus" artifacts="$build/artifacts"  # where they always were
mkdir -p "$corpus" "$artifacts"
if [ "$name" = model_loader ]; then
  seeds="$build/seeds"
  rm -rf "$seeds" && mkdir -p "$seeds"
  "$build/model_seed_corpus" "$seeds"
else
  seeds="$src/seeds/$name"
fi
dict=()
[ -f "$src/$name.dict" ] && dict=(-dict="$src/$name.dict")
[ "$name" = model_loader ] && dict=(-dict="$src/model.dict")
"$build/${name}_fuzz" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
  "${dict[@]}" -artifact_prefix="$artifacts/" "$@" "$corpus" "$seeds"
