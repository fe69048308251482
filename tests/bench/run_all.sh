#!/usr/bin/env bash
# Every benchmark in one invocation (`make bench`), each beside its peers from ../shared/peers
# measured in the same run: MFCC (numpy, meyda, essentia.js…), Baum-Welch (numpy, pomegranate),
# batch inversion (native vs wasm; factorised vs literal eq. 7), training (native vs wasm) and
# the in-browser engine and face. Prints each report; nothing is asserted. Needs ../shared
# (the peers' set-up runs once).
set -uo pipefail
cd "$(dirname "$0")/../.."
export PEERS_WORK=${PEERS_WORK:-/tmp/avhmm-peers}
[ -d ../shared/peers ] || { echo "bench: needs ../shared/peers beside the checkout" >&2; exit 2; }
[ -d "$PEERS_WORK/node/node_modules" ] || ../shared/peers/setup.sh
section() { printf '\n===== %s =====\n' "$1"; }
section "MFCC"; tests/bench/bench_mfcc.sh
section "Baum-Welch"; tests/bench/bench_hmm.sh
section "Inversion, N=4 M=2 full tc=5 (models/default), 60 s of speech"
wav=../shared/peers/data/digits_es_11025.wav
build/native/tests/bench/avhmm_inversion_bench models/default.json "$wav"
node tests/bench/inversion_bench_wasm.mjs models/default.json "$wav"
section "Inversion, N=19 M=3 diagonal tc=5"
mkdir -p build/bench
build/native/tools/avhmm corpus synth -o build/bench/synth --seed 1 --utterances 100 --force > /dev/null
build/native/tools/avhmm train build/bench/synth -o build/bench/diag19.json -N 19 -M 3 --covariance diagonal -q
build/native/tests/bench/avhmm_inversion_bench build/bench/diag19.json "$wav"
node tests/bench/inversion_bench_wasm.mjs build/bench/diag19.json "$wav"
section "Training: Baum-Welch per iteration, native vs wasm, GRID s1"; node tests/bench/training_bench_wasm.mjs
section "In-browser engine"; node tests/bench/engine_page.mjs
section "Engine in node (no page), 60 s of GRID s1 at 16 kHz, the models engine_page.mjs trained"
sox $(ls ../shared/data/grid_s1/audio/*.wav | head -20) build/bench/grid60.wav
for m in bench_grid bench_n19_m3_diag; do node tests/bench/engine_node.mjs build/test-models/$m.json build/bench/grid60.wav; done
section "Face frame rate"; node tests/bench/face_fps.mjs
