#!/usr/bin/env bash
# The `avhmm train --preset` recipes side by side (part of `make reproduce`; runs alone too):
# every preset trained on GRID s1 on two held-out splits (every 5th utterance from 0, and from 2),
# scored batch (HMMI), streaming (the live engine's inversion at the model's lag) and by the
# two baselines on the same model (MMSE, Viterbi), plus lip-opening r on the EMA voices beside
# the level meter; then the ablation from the paper's configuration to the shipped one and on
# to best, one change at a time, each row adding its flags to the rows above (seed 3 but the last).
# Writes $W/presets.csv: kind,name,flags,split,acc,amse,acc_streaming,acc_mmse,acc_viterbi,
#   amse_mmse,amse_viterbi,ema_opening_r,ema_level_r   (kind = preset | ablation)
# Needs the corpora tools/reproduce.sh imports ($W/grid, $W/haskins, $W/mocha).
set -euo pipefail
cd "$(dirname "$0")/.."
CLI=${CLI:-build/native/tools/avhmm}
W=${W:-build/reproduce}
. tools/reproduce_common.sh
need_corpora reproduce_presets grid haskins mocha
# The flags a preset stands for, as `train --list-presets` prints them ("  = FLAGS").
preset_flags() { "$CLI" train --list-presets | awk -v p="$1" '$0 == p { getline; getline; sub(/^  = /, ""); print; exit }'; }

# score KIND NAME FLAGS SPLIT-OFFSET MODEL-PREFIX: one CSV row for a trained model.
score() {
  local kind=$1 name=$2 flags=$3 offset=$4 m=$5 split=(--part test --every 5 --offset "$4")
  "$CLI" eval "$m.json" "$W/grid" "${split[@]}" --json > "${m}_hmmi.json"
  "$CLI" eval "$m.json" "$W/grid" "${split[@]}" --json --streaming > "${m}_stream.json"
  "$CLI" eval "$m.json" "$W/grid" "${split[@]}" --json --method mmse > "${m}_mmse.json"
  "$CLI" eval "$m.json" "$W/grid" "${split[@]}" --json --method viterbi > "${m}_viterbi.json"
  for c in haskins mocha; do "$CLI" eval "$m.json" "$W/$c" --opening --json > "${m}_$c.json"; done
  echo "$kind,\"$name\",\"$flags\",$offset,$(field "${m}_hmmi.json" acc),$(field "${m}_hmmi.json" amse),$(field "${m}_stream.json" acc),$(field "${m}_mmse.json" acc),$(field "${m}_viterbi.json" acc),$(field "${m}_mmse.json" amse),$(field "${m}_viterbi.json" amse),$(ema "${m}_haskins.json" "${m}_mocha.json")" >> "$tmp"
}

presets=(paper-full paper-diagonal shipped best)
# Cumulative: each adds its flags to all the rows above it.
ablation=(
  "paper's configuration (N=4 M=2 full, tc=5, K=2)|--states 4 --mixtures 2 --covariance full --context 5 --components 2 --iterations 20 --seed 3 --kernel portable"
  "+ c0|--c0"
  "+ 8 states|--states 8"
  "+ context 3|--context 3"
  "+ adaptive CMVN over 2 s|--adapt-seconds 2"
  "+ output smoothing, 1 frame|--smoothing 1"
  "+ warped copies 0.9, 1.1 (= shipped)|--augment-warp 0.9,1.1"
  "+ 10 states, 3 mixtures|--states 10 --mixtures 3"
  "+ visual deltas, trajectory inversion|--visual-deltas 1"
  "seed 2 instead of 3 (= best)|--seed 2"
)
out="$W/presets.csv"
tmp="$out.tmp"
echo "kind,name,flags,split,acc,amse,acc_streaming,acc_mmse,acc_viterbi,amse_mmse,amse_viterbi,ema_opening_r,ema_level_r" > "$tmp"
total=$(( ${#presets[@]} * 2 + ${#ablation[@]} )); n=0
for p in "${presets[@]}"; do
  flags=$(preset_flags "$p")
  [ -n "$flags" ] || { echo "reproduce_presets: train --list-presets has no preset $p" >&2; exit 2; }
  for offset in 0 2; do
    n=$((n + 1)); printf '\r  presets: %s, split offset %d (%d of %d)   ' "$p" "$offset" "$n" "$total" >&2
    m="$W/preset_${p}_o$offset"
    "$CLI" train "$W/grid" --part train --every 5 --offset "$offset" --preset "$p" -o "$m.json" --quiet > /dev/null
    score preset "$p" "$flags" "$offset" "$m"
  done
done
declare -A value=()  # flag -> value ("" for a switch); order = the order flags were first given
order=()
for k in "${!ablation[@]}"; do
  IFS='|' read -r name flags <<< "${ablation[$k]}"
  read -r -a tokens <<< "$flags"
  for ((i = 0; i < ${#tokens[@]}; i++)); do  # a later value of a flag replaces the earlier one
    f=${tokens[i]} v=""
    if (( i + 1 < ${#tokens[@]} )) && [[ ${tokens[i+1]} != --* ]]; then v=${tokens[i+1]}; i=$((i + 1)); fi
    [[ -v "value[$f]" ]] || order+=("$f")
    value[$f]=$v
  done
  args=()
  for f in "${order[@]}"; do args+=("$f"); [ -z "${value[$f]}" ] || args+=("${value[$f]}"); done
  n=$((n + 1)); printf '\r  ablation: step %d (%d of %d)   ' "$k" "$n" "$total" >&2
  m="$W/ablation_$k"
  "$CLI" train "$W/grid" --part train --every 5 -o "$m.json" "${args[@]}" --quiet > /dev/null
  score ablation "$name" "$flags" 0 "$m"
done
echo >&2
mv "$tmp" "$out"
