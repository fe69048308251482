#!/usr/bin/env bash
# Rebuilds the shipped default model, models/default.json + models/default.bin, from
# sources alone, byte for byte (`make model`):
#   1. a synthetic audio-visual corpus of Spanish digit strings (espeak-ng + the articulatory
#      model, docs/articulatory_model.md), one voice, 30 fps, 11025 Hz audio;
#   2. stage 1: Baum-Welch on it, full covariance, N = 4, M = 2, tc = 5, K = 2 (the paper's
#      best configuration);
#   3. a speech-only corpus of the same task spoken by 25 voices (13 male, 12 female variants);
#   4. stage 2: the audio Gaussians re-estimated on it, fed back by the paper's rule (on
#      held-out voices it beat the conditional rule: docs/reproduction.md).
# Both trainings take the portable distance kernel (--kernel portable): the same bits on every
# CPU, where the default would take AVX2+FMA where present and round differently (~1e-15).
# Environment (for tests of the same pipeline at reduced size): OUT (default
# models/default.json), WORK (build/model-work), AV_UTTERANCES (200), SPEECH_UTTERANCES (250),
# ITERATIONS (30), CLI (build/native/tools/avhmm).
set -euo pipefail
cd "$(dirname "$0")/.."
CLI=${CLI:-build/native/tools/avhmm}
OUT=${OUT:-models/default.json}
WORK=${WORK:-build/model-work}
AV_UTTERANCES=${AV_UTTERANCES:-200}
SPEECH_UTTERANCES=${SPEECH_UTTERANCES:-250}
ITERATIONS=${ITERATIONS:-30}
# The model records its training date; a fixed one makes the bytes reproducible.
export SOURCE_DATE_EPOCH=${SOURCE_DATE_EPOCH:-1765584000}  # 2025-12-13T00:00:00Z
mkdir -p "$WORK"
"$CLI" corpus synth -o "$WORK/av" --seed 1 --utterances "$AV_UTTERANCES" --force
"$CLI" corpus synth -o "$WORK/speech" --seed 2 --utterances "$SPEECH_UTTERANCES" --speakers 25 --audio-only --force
"$CLI" train "$WORK/av" -o "$WORK/stage1.json" --states 4 --mixtures 2 --covariance full --context 5 --kernel portable \
  --components 2 --seed 1 --iterations "$ITERATIONS" --quiet
"$CLI" adapt "$WORK/stage1.json" "$WORK/speech" -o "$OUT" --feedback paper --iterations "$ITERATIONS" --kernel portable --quiet
"$CLI" info "$OUT" | head -20
