#!/usr/bin/env bash
# MFCC benchmark (not a test): the native core, the wasm module (node), and the numpy
# reference, meyda and essentia.js peers on the same audio in one invocation; prints the
# real-time factors (audio seconds per compute second) side by side.
#
#   tests/bench/bench_mfcc.sh [IN.wav]
#     IN       default ../shared/peers/data/digits_es_11025_10min_unique.wav (600 s)
#     REPEAT   inner-loop repeats per program, best reported (default 5: the machine is noisy)
#     ESSENTIA_REPEAT  the same for essentia.js (default 1: one repeat takes 40-130 s)
#     PEERS_WORK  the peers' work folder (default /tmp/avhmm-peers); needs
#                 PEERS_WORK=... ../shared/peers/setup.sh once (npm packages of the node peers)
# "inner" = samples → coefficient matrix inside the process (no file I/O), as the peers
# measure it. avhmm runs on the peers' settings (W 736, NFFT 1024, 26 bands, c0..c12);
# stream128 feeds 128-sample blocks (an AudioWorklet quantum) and takes frames after each.
set -euo pipefail
cd "$(dirname "$0")/../.."
IN=${1:-../shared/peers/data/digits_es_11025_10min_unique.wav}
PEERS=../shared/peers
export PEERS_WORK=${PEERS_WORK:-/tmp/avhmm-peers}
export REPEAT=${REPEAT:-5}
NATIVE=build/native/tests/bench/avhmm_mfcc_bench
[ -f "$IN" ] || { echo "bench_mfcc.sh: no $IN" >&2; exit 2; }
[ -x "$NATIVE" ] || { echo "bench_mfcc.sh: build $NATIVE first (cmake --build build/native)" >&2; exit 2; }
[ -f build/wasm/wasm/avhmm.mjs ] || { echo "bench_mfcc.sh: build the wasm module first (cmake --build build/wasm)" >&2; exit 2; }
[ -d "$PEERS_WORK/node/node_modules" ] ||
  { echo "bench_mfcc.sh: run PEERS_WORK=$PEERS_WORK $PEERS/setup.sh first" >&2; exit 2; }

TMP=$(mktemp -d); trap 'rm -rf "$TMP"' EXIT
LOG=$TMP/timing.txt
echo "input=$IN repeat=$REPEAT cores=$(nproc) date=$(date -Is)"
peer() {  # name command...: keeps the TIMING line of a peer's stderr
  local name=$1; shift
  echo "running $name ..." >&2
  if ! "$@" 2>"$TMP/$name.err" >/dev/null; then
    echo "bench_mfcc.sh: $name failed:" >&2; tail -3 "$TMP/$name.err" >&2; return 0
  fi
  grep '^TIMING' "$TMP/$name.err" | tail -1 >>"$LOG"
}
echo "running avhmm native ..." >&2
"$NATIVE" "$IN" >>"$LOG"
echo "running avhmm wasm ..." >&2
node tests/bench/mfcc_bench_wasm.mjs "$IN" >>"$LOG"
peer numpy "$PEERS/with_refblas.sh" /usr/bin/python3 "$PEERS/mfcc_numpy.py" "$IN" "$TMP/numpy.csv"
peer meyda node "$PEERS/mfcc_meyda.js" "$IN" "$TMP/meyda.csv"
REPEAT=${ESSENTIA_REPEAT:-1} peer essentia node "$PEERS/mfcc_essentia.js" "$IN" "$TMP/essentia.csv"

awk '
  function field(name,   i, kv) {
    for (i = 1; i <= NF; ++i) { split($i, kv, "="); if (kv[1] == name) return kv[2] }
    return ""
  }
  /^TIMING/ {
    p = field("peer"); sub(/\.js$/, "", p); m = field("mode"); if (m == "") m = "batch"
    key = p " " m; keys[++n] = key
    inner[key] = field("inner_s"); rtf[key] = field("rtf_inner"); first[key] = field("rtf_inner_first")
    if (!(p in best) || rtf[key] + 0 > best[p] + 0) best[p] = rtf[key]
  }
  END {
    printf "\n%-28s %10s %12s %14s\n", "program mode", "inner_s", "RTF (best)", "RTF (first)"
    for (i = 1; i <= n; ++i) printf "%-28s %10s %12s %14s\n", keys[i], inner[keys[i]], rtf[keys[i]], first[keys[i]] == "" ? "-" : first[keys[i]]
    printf "\n"
    if (best["meyda"] > 0)
      printf "wasm / meyda     = %6.1fx (offline) %6.1fx (stream128)   target >= 10x\n", rtf["avhmm-wasm offline"] / best["meyda"], rtf["avhmm-wasm stream128"] / best["meyda"]
    if (best["essentia"] > 0)
      printf "wasm / essentia  = %6.1fx (offline) %6.1fx (stream128)   target >= 50x\n", rtf["avhmm-wasm offline"] / best["essentia"], rtf["avhmm-wasm stream128"] / best["essentia"]
    if (best["numpy"] > 0)
      printf "native / numpy   = %6.2fx (offline) %6.2fx (stream128)   target >= 1x\n", rtf["avhmm-native offline"] / best["numpy"], rtf["avhmm-native stream128"] / best["numpy"]
  }' "$LOG"
