#!/usr/bin/env bash
# Baum-Welch seconds per iteration, side by side with the peers, in one invocation:
# avhmm (this build, and a -march=native build of the same sources), hmm_numpy.py and
# pomegranate 0.14.8 (../shared/peers), each with Debian's reference BLAS and with OpenBLAS
# (1 thread), on the peers' 10-minute data, N=4 M=2 full and N=19 M=3 diagonal, all from the
# same k-means initial model (hmm_numpy.py --save-init), one core each.
#
#   tests/bench/bench_hmm.sh [SET]        SET: 10min_unique (default) | 1min
# Environment: PEERS_WORK (default /tmp/avhmm-peers), ITERS (10), BLAS ("ref openblas"),
# NATIVE_ARCH (1: also build and run build/bench-march-native; 0: skip).
# Logs: $PEERS_WORK/out/avhmm_bench/; the summary table is printed at the end.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
PEERS=$ROOT/../shared/peers
[ -d "$PEERS" ] || { echo "bench_hmm.sh: needs ../shared/peers beside the checkout" >&2; exit 2; }
export PEERS_WORK=${PEERS_WORK:-/tmp/avhmm-peers}
SET=${1:-10min_unique}
ITERS=${ITERS:-10}
BLAS=${BLAS:-"ref openblas"}
NATIVE_ARCH=${NATIVE_ARCH:-1}
PY=/usr/bin/python3
DATA=$PEERS_WORK/data/hmm_$SET
OUT=$PEERS_WORK/out/avhmm_bench
mkdir -p "$OUT"

[ -f "$DATA/seq_000.csv" ] || "$PEERS/make_data.sh" "$SET"

echo "== building avhmm_hmm_bench (build/native)" >&2
flock /tmp/avhmm-native.lock cmake --build "$ROOT/build/native" --target avhmm_hmm_bench >&2
BENCHES=("portable:$ROOT/build/native/tests/bench/avhmm_hmm_bench")
if [ "$NATIVE_ARCH" = 1 ]; then
  echo "== building avhmm_hmm_bench with -march=native (build/bench-march-native)" >&2
  [ -f "$ROOT/build/bench-march-native/build.ninja" ] ||
    cmake -S "$ROOT" -B "$ROOT/build/bench-march-native" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_CXX_FLAGS=-march=native >&2
  cmake --build "$ROOT/build/bench-march-native" --target avhmm_hmm_bench >&2
  BENCHES+=("march-native:$ROOT/build/bench-march-native/tests/bench/avhmm_hmm_bench")
fi

per_iter() { sed -n 's/^TIMING.* per_iter_s=\([0-9.]*\).*/\1/p' "$1"; }
field() { sed -n "s/^TIMING.* $2=\([0-9.]*\).*/\1/p" "$1"; }
# Largest relative difference of two LL trajectories (hmm_numpy / avhmm format: iter k, final).
ll_diff() {
  $PY - "$1" "$2" <<'PYEOF'
import re, sys
def lls(p):
    return [float(x) for x in re.findall(r"^(?:iter\s+\d+|final)\s+LL=(-?[0-9.]+)", open(p).read(), re.M)]
a, b = lls(sys.argv[1]), lls(sys.argv[2])
n = min(len(a), len(b))
print(f"{max(abs(x - y) / abs(x) for x, y in zip(a[:n], b[:n])):.1e} over {n} LLs" if n else "n/a")
PYEOF
}

SUMMARY=$OUT/summary_${SET}.txt
: > "$SUMMARY"
for CFG in "4 2 full" "19 3 diag"; do
  set -- $CFG; N=$1; M=$2; C=$3; TAG=${SET}_N${N}M${M}_${C}; INIT=$OUT/init_$TAG.json
  echo "== $TAG" >&2
  "$PEERS/with_refblas.sh" $PY "$PEERS/hmm_numpy.py" -N $N -M $M --cov $C --iters 0 --save-init "$INIT" "$DATA" > /dev/null
  for B in "${BENCHES[@]}"; do
    name=${B%%:*}; exe=${B#*:}
    "$exe" --init "$INIT" --sequences "$DATA" --iterations "$ITERS" > "$OUT/${TAG}_avhmm_$name.log"
  done
  for BL in $BLAS; do
    wrap=$PEERS/with_refblas.sh; [ "$BL" = openblas ] && wrap=$PEERS/with_openblas.sh
    "$wrap" $PY "$PEERS/hmm_numpy.py" -N $N -M $M --cov $C --iters "$ITERS" --init "$INIT" "$DATA" \
      > "$OUT/${TAG}_numpy_$BL.log" 2>&1 || echo "numpy ($BL) failed" >&2
    "$wrap" $PY "$PEERS/hmm_pomegranate.py" -N $N -M $M --cov $C --iters "$ITERS" --init "$INIT" "$DATA" \
      > "$OUT/${TAG}_pomegranate_$BL.log" 2>&1 || echo "pomegranate ($BL) failed" >&2
  done
  {
    echo "$TAG ($ITERS iterations, seconds per iteration, one core)"
    for B in "${BENCHES[@]}"; do
      name=${B%%:*}; log=$OUT/${TAG}_avhmm_$name.log
      printf "  avhmm %-13s %8s s   GEMM %6s GFLOP/s   accumulation %6s GFLOP/s (pairs accumulated) = %s of GEMM   LL vs numpy(ref): %s\n" \
        "$name" "$(per_iter "$log")" "$(field "$log" gemm_gflops)" "$(field "$log" accumulation_gflops)" \
        "$(field "$log" accumulation_fraction)" "$(ll_diff "$OUT/${TAG}_numpy_ref.log" "$log" 2>/dev/null || echo n/a)"
    done
    for BL in $BLAS; do
      for P in numpy pomegranate; do
        printf "  %-19s %8s s\n" "$P ($BL)" "$(per_iter "$OUT/${TAG}_${P}_$BL.log")"
      done
    done
    for B in "${BENCHES[@]}"; do
      name=${B%%:*}; ours=$(per_iter "$OUT/${TAG}_avhmm_$name.log")
      for BL in $BLAS; do
        p=$(per_iter "$OUT/${TAG}_numpy_$BL.log")
        [ -n "$p" ] && [ -n "$ours" ] &&
          awk -v n="$name" -v b="$BL" -v p="$p" -v o="$ours" 'BEGIN { printf "  avhmm %s vs hmm_numpy.py (%s): %.1fx faster\n", n, b, p / o }'
        p=$(per_iter "$OUT/${TAG}_pomegranate_$BL.log")
        [ -n "$p" ] && [ -n "$ours" ] &&
          awk -v n="$name" -v b="$BL" -v p="$p" -v o="$ours" 'BEGIN { printf "  avhmm %s vs pomegranate (%s): %.1fx faster\n", n, b, p / o }'
        true
      done
    done
  } | tee -a "$SUMMARY"
done
echo "summary: $SUMMARY" >&2
