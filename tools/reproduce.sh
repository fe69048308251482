#!/usr/bin/env bash
# Reproduces the paper's experiment (Terissi & Gómez 2008) and writes docs/reproduction.md
# with its figures in docs/figures/ (`make reproduce`). Every number in the report is read
# from a file this script writes under build/reproduce/.
#   - synthetic Spanish digits (always) and GRID speaker s1 (when ../shared/data/grid_s1 exists):
#     AMSE/ACC over N × M for full and diagonal covariance (Fig. 3), HMMI vs the Viterbi and
#     MMSE baselines, the paper's two headline configurations;
#   - true vs estimated trajectories (Fig. 4); streaming vs batch; stage-2 feedback rules on
#     held-out voices;
#   - real voices: GRID-trained models (the paper's configuration, the shipped one, stage 2 on
#     real speech of many speakers) scored by lip-opening r on EMA voices they never heard;
#   - the `train --preset` recipes on two splits with both baselines, and the ablation from the
#     paper's configuration to the shipped one (tools/reproduce_presets.sh).
# Default: a reduced grid (N ∈ {2,4,8}, M ∈ {1,2,3}, tc = 5; minutes on 2 cores).
# REPRODUCE_FULL=1: the paper's grid N 3..20, M 2..19, tc 2..5 (2592 trainings: a cluster job,
# see docs/accuracy.md, "Reproducing the paper").
set -euo pipefail
cd "$(dirname "$0")/.."
CLI=${CLI:-build/native/tools/avhmm}
W=build/reproduce
SHARED=../shared
mkdir -p "$W" docs/figures
started=$(date +%s)
export SOURCE_DATE_EPOCH=${SOURCE_DATE_EPOCH:-1765584000}
if [ "${REPRODUCE_FULL:-0}" = 1 ]; then
  GRID_ARGS=(--states 3:20 --mixtures 2:19 --context 2:5)
else
  GRID_ARGS=(--states 2,4,8 --mixtures 1,2,3 --context 5)
fi
log() { printf '[%4ds] %s\n' $(( $(date +%s) - started )) "$*" >&2; }
# The grid plus the paper's two headline configurations on corpus $W/NAME (train/test split
# inside it), appended to $W/NAME_results.csv (finished tasks are skipped on a rerun).
sweep_corpus() {
  local corpus="$W/$1" results="$W/$1_results.csv"
  local split=(--train-part train --test-part test -o "$results")
  "$CLI" sweep "$corpus" "$corpus" "${GRID_ARGS[@]}" --covariance full,diagonal "${split[@]}"
  "$CLI" sweep "$corpus" "$corpus" --states 4 --mixtures 2 --context 5 --covariance full "${split[@]}"
  "$CLI" sweep "$corpus" "$corpus" --states 19 --mixtures 3 --context 5 --covariance diagonal "${split[@]}"
}

# --- synthetic corpus: one voice, train/test split by utterance -----------------------------
log "synthetic corpora"
"$CLI" corpus synth -o "$W/synth" --seed 1 --utterances 250 --force > /dev/null
"$CLI" corpus synth -o "$W/synth_voices" --seed 3 --utterances 40 --speakers 8 --force > /dev/null
"$CLI" corpus synth -o "$W/synth_speech" --seed 2 --utterances 250 --speakers 25 --audio-only --force > /dev/null
log "synthetic sweep"
sweep_corpus synth

log "stage 2 on held-out voices"
"$CLI" train "$W/synth" -o "$W/synth_stage1.json" --part train --quiet > /dev/null
for rule in paper conditional; do
  "$CLI" adapt "$W/synth_stage1.json" "$W/synth_speech" -o "$W/synth_$rule.json" --feedback "$rule" --quiet > "$W/adapt_$rule.txt"
done
for m in stage1 paper conditional; do
  "$CLI" eval "$W/synth_$m.json" "$W/synth_voices" --json > "$W/voices_$m.json"
done

# --- GRID ----------------------------------------------------------------------------------
if [ -d "$SHARED/data/grid_s1" ]; then
  log "GRID import"
  "$CLI" corpus import grid "$SHARED/data/grid_s1" -o "$W/grid" --force > /dev/null
  log "GRID sweep"
  sweep_corpus grid
  log "GRID headline model, baselines, streaming, trajectories"
  "$CLI" train "$W/grid" -o "$W/grid_n4m2.json" --part train --quiet > /dev/null
  for method in hmmi mmse viterbi; do
    "$CLI" eval "$W/grid_n4m2.json" "$W/grid" --part test --method "$method" --json > "$W/grid_eval_$method.json"
  done
  "$CLI" eval "$W/grid_n4m2.json" "$W/grid" --part test --init random --json > "$W/grid_eval_random.json"
  for lag in 0 2 6; do
    "$CLI" eval "$W/grid_n4m2.json" "$W/grid" --part test --streaming --lag "$lag" --json > "$W/grid_stream_L$lag.json"
  done
  rm -rf "$W/grid_tracks"
  "$CLI" eval "$W/grid_n4m2.json" "$W/grid" --part test --dump "$W/grid_tracks" > /dev/null
  first_track=$(ls "$W/grid_tracks" | head -1)
  "$CLI" plot "$W/grid_results.csv" -o "$W/figures_grid" --trajectory "$W/grid_tracks/$first_track" > /dev/null
else
  log "GRID: $SHARED/data/grid_s1 is absent, skipped"
fi

# --- Real voices: GRID-trained models on the EMA voices they never heard -------------------
# Lip-opening r (eval --opening) on held-out GRID and on the Haskins + MOCHA EMA voices, beside
# the level meter; stage 2 on the 387 real speakers of speech_multi with both feedback rules.
if [ -d "$SHARED/data/grid_s1" ] && [ -d "$SHARED/data/haskins_ieee" ] && [ -d "$SHARED/data/mocha_timit" ] &&
   [ -d "$SHARED/data/speech_multi" ]; then
  log "real voices: corpora"
  "$CLI" corpus import ema "$SHARED/data/haskins_ieee" -o "$W/haskins" --sensors UL,LL,JAW --frame-rate 25 --force 2> /dev/null
  "$CLI" corpus import ema "$SHARED/data/mocha_timit" -o "$W/mocha" --sensors UL,LL,JAW --frame-rate 25 --force 2> /dev/null
  "$CLI" corpus import speech "$SHARED/data/speech_multi/librispeech" "$SHARED/data/speech_multi/speechocean762" \
    -o "$W/speech_multi" --name speech_multi --force 2> /dev/null
  if [ -d "$SHARED/data/talking_pd" ]; then  # development and evaluation only (its SOURCE.txt)
    "$CLI" corpus import landmarks68 "$SHARED/data/talking_pd" -o "$W/talking_pd" --frame-rate 25 --force 2> /dev/null
  fi
  log "real voices: models"
  shipped=(--states 8 --mixtures 2 --context 3 --c0 --kernel portable)  # tools/make_model.sh's, less its notice
  "$CLI" train "$W/grid" -o "$W/rv_paper.json" --part train --quiet > /dev/null
  "$CLI" train "$W/grid" -o "$W/rv_c0.json" --part train "${shipped[@]}" --quiet > /dev/null
  for seed in 1 2 3; do
    "$CLI" train "$W/grid" -o "$W/rv_adaptive_s$seed.json" --part train "${shipped[@]}" --adapt-seconds 2 --smoothing 1 \
      --seed "$seed" --quiet > /dev/null
    # The same heard as from other vocal-tract lengths (train --augment-warp); 0.9,1.1 is shipped.
    for warps in 0.9,1.1 0.85,1.15 0.9,0.95,1.05,1.1 0.8,0.9,1.1,1.2; do
      "$CLI" train "$W/grid" -o "$W/rv_warp${warps//,/_}_s$seed.json" --part train "${shipped[@]}" --adapt-seconds 2 \
        --smoothing 1 --augment-warp "$warps" --seed "$seed" --quiet > /dev/null
    done
  done
  cp "$W/rv_warp0.9_1.1_s3.json" "$W/rv_shipped.json"; cp "$W/rv_warp0.9_1.1_s3.bin" "$W/rv_shipped.bin"  # = models/default
  for rule in paper conditional; do
    "$CLI" adapt "$W/rv_shipped.json" "$W/speech_multi" -o "$W/rv_stage2_$rule.json" --feedback "$rule" --kernel portable --quiet > /dev/null
  done
  log "real voices: scores"
  score_rv() {  # score_rv NAME MODEL [eval flags]: GRID held out (ACC, opening) and the EMA voices
    local name=$1 model=$2; shift 2
    "$CLI" eval "$model" "$W/grid" --part test --json "$@" > "$W/rv_${name}_grid.json"
    "$CLI" eval "$model" "$W/grid" --part test --opening --json "$@" > "$W/rv_${name}_grid_opening.json"
    for c in haskins mocha; do "$CLI" eval "$model" "$W/$c" --opening --json "$@" > "$W/rv_${name}_$c.json"; done
    if [ -f "$W/talking_pd/corpus.json" ]; then  # 9 more speakers, continuous speech; sound ~120 ms late
      "$CLI" eval "$model" "$W/talking_pd" --opening --json "$@" > "$W/rv_${name}_talking_pd.json"
      "$CLI" eval "$model" "$W/talking_pd" --opening --json --av-offset-ms 120 "$@" > "$W/rv_${name}_talking_pd_120.json"
    fi
  }
  for m in paper c0 stage2_paper stage2_conditional; do score_rv "$m" "$W/rv_$m.json"; done
  for seed in 1 2 3; do
    score_rv "adaptive_s$seed" "$W/rv_adaptive_s$seed.json"
    for warps in 0.9_1.1 0.85_1.15 0.9_0.95_1.05_1.1 0.8_0.9_1.1_1.2; do score_rv "warp${warps}_s$seed" "$W/rv_warp${warps}_s$seed.json"; done
  done
  score_rv unsmoothed_s1 "$W/rv_adaptive_s1.json" --smooth 0  # adaptive CMVN without the output smoothing
  score_rv shipped_streaming "$W/rv_shipped.json" --streaming  # the page's engine (lag 2)
  if [ -f "$W/talking_pd/corpus.json" ]; then
    "$CLI" eval "$W/rv_shipped.json" "$W/talking_pd" --opening --scan-offsets 280 > "$W/rv_talking_pd_offsets.txt"
  fi
else
  log "real voices: needs $SHARED/data/{grid_s1,haskins_ieee,mocha_timit,speech_multi}, skipped"
fi
# --- Accuracy against latency: contexts P:F and lags for the live model ---------------------
if [ -f "$W/grid/corpus.json" ] && [ -f "$W/haskins/corpus.json" ] && [ -f "$W/mocha/corpus.json" ]; then
  log "accuracy against latency"
  CLI="$CLI" W="$W" tools/reproduce_latency.sh
else
  log "accuracy against latency: needs the GRID and EMA corpora, skipped"
fi
# --- The train presets, both splits, baselines, and the ablation to the shipped recipe ------
if [ -f "$W/grid/corpus.json" ] && [ -f "$W/haskins/corpus.json" ] && [ -f "$W/mocha/corpus.json" ]; then
  log "presets and ablation"
  CLI="$CLI" W="$W" tools/reproduce_presets.sh
else
  log "presets: needs the GRID and EMA corpora, skipped"
fi
"$CLI" plot "$W/synth_results.csv" -o "$W/figures_synth" > /dev/null

ended=$(date +%s)
printf '%s\n' "$(( ended - started ))" > "$W/elapsed_s.txt"
/usr/bin/python3 tools/plot/write_report.py "$W" docs/reproduction.md docs/figures
log "wrote docs/reproduction.md"
