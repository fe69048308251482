#!/usr/bin/env bash
# The condition table of docs/robustness.md: how the face follows unheard voices (the EMA
# voices: Haskins F01, F01 fast, M01, M04 and MOCHA fsew0) through noise, other talkers, a
# room, a codec, the telephone band and 8 kHz audio, beside the level meter. Each condition
# is a copy of the corpora made by `avhmm degrade` with a fixed seed; the babble is made of
# speechocean762's talkers, which no shipped model's training (LibriSpeech voices) has heard.
#   tools/robustness.sh [MODEL.json ...]     (default: models/default.json models/live.json)
# Prints one markdown row per condition: batch and streaming r per model, then the level meter;
# r is the mean over the five utterances (`avhmm eval --opening`).
# Environment: CLI (build/native/tools/avhmm), DATA (../shared/data), WORK (build/robustness),
# SEED (1), CONDITIONS (the list below, space-separated).
set -euo pipefail
cd "$(dirname "$0")/.."
CLI=${CLI:-build/native/tools/avhmm}
DATA=${DATA:-../shared/data}
WORK=${WORK:-build/robustness}
SEED=${SEED:-1}
CONDITIONS=${CONDITIONS:-"clean pink:20 pink:10 babble:10 babble:5 babble:0 room:0.5 mp3:24 phone rate:8000 phone,rate:8000"}
MODELS=("$@")
[ ${#MODELS[@]} -gt 0 ] || MODELS=(models/default.json models/live.json)
for d in haskins_ieee mocha_timit speech_multi/speechocean762; do
  [ -d "$DATA/$d" ] || { echo "robustness: $DATA/$d is missing (the shared data folder)" >&2; exit 2; }
done
mkdir -p "$WORK"
[ -f "$WORK/haskins/corpus.json" ] || "$CLI" corpus import ema "$DATA/haskins_ieee" -o "$WORK/haskins" --sensors UL,LL,JAW --frame-rate 25 >/dev/null
[ -f "$WORK/mocha/corpus.json" ] || "$CLI" corpus import ema "$DATA/mocha_timit" -o "$WORK/mocha" --sensors UL,LL,JAW --frame-rate 25 >/dev/null

# "r level" of one model on one corpus: the mean line of eval --opening, as the two numbers.
score() {  # model corpus [--streaming]
  "$CLI" eval "$1" "$2" --opening ${3:-} | awk '/^mean over/ {print $5, $8}'
}
# The utterance-weighted mean of the two corpora's "r level" pairs (4 and 1 utterances).
pooled() {  # "r level" (haskins) "r level" (mocha)
  awk -v a="$1" -v b="$2" 'BEGIN {split(a, x, " "); split(b, y, " "); printf "%.3f %.3f", (4*x[1]+y[1])/5, (4*x[2]+y[2])/5}'
}

header="| condition |"; rule="|---|"
for m in "${MODELS[@]}"; do
  n=$(basename "$m" .json); header+=" $n batch | $n streaming |"; rule+="---|---|"
done
echo "$header level meter |"; echo "$rule---|"
for c in $CONDITIONS; do
  tag=${c//[:,]/_}
  for corpus in haskins mocha; do
    if [ "$c" = clean ]; then
      ln -sfn "$(realpath "$WORK/$corpus")" "$WORK/$corpus-$tag"
    elif [ ! -f "$WORK/$corpus-$tag/corpus.json" ]; then
      "$CLI" degrade "$WORK/$corpus" -o "$WORK/$corpus-$tag" --condition "$c" --seed "$SEED" \
        --voices "$DATA/speech_multi/speechocean762" --force >/dev/null
    fi
  done
  row="| $c |"; level=""
  for m in "${MODELS[@]}"; do
    for mode in "" --streaming; do
      p=$(pooled "$(score "$m" "$WORK/haskins-$tag" $mode)" "$(score "$m" "$WORK/mocha-$tag" $mode)")
      row+=" ${p% *} |"; level=${p#* }
    done
  done
  echo "$row $level |"
done
