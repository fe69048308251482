#!/usr/bin/env bash
# Accuracy against latency (part of `make reproduce`; runs alone too): the shipped recipe
# (N = 8, M = 2 full, c0, adaptive CMVN 2 s, K = 2) trained on GRID s1's train split with
# contexts of P past and F future frames, each inverted as the live engine would at lag L,
# over seeds 1-3. Writes $W/latency_tradeoff.csv: config,context,lag,seed,latency_ms,acc,
# grid_opening_r,ema_opening_r,ema_level_r (the EMA voices: Haskins + MOCHA, 5 utterances).
# Needs the corpora tools/reproduce.sh imports ($W/grid, $W/haskins, $W/mocha).
set -euo pipefail
cd "$(dirname "$0")/.."
CLI=${CLI:-build/native/tools/avhmm}
W=${W:-build/reproduce}
. tools/reproduce_common.sh
need_corpora reproduce_latency grid haskins mocha
recipe=(--states 8 --mixtures 2 --c0 --adapt-seconds 2 --kernel portable)
# name | train --context | extra train flags | eval flags (batch, or streaming at lag L)
configs=(
  "tc5-batch|5||"
  "tc5-L2|5||--streaming --lag 2"
  "tc3-L2|3||--streaming --lag 2"
  "tc3-L0|3||--streaming --lag 0"
  "5:1-L0|5:1||--streaming --lag 0"
  "3:1-L0|3:1||--streaming --lag 0"
  "2:1-L0|2:1||--streaming --lag 0"
  "6:0-L1|6:0||--streaming --lag 1"
  "3:0-L0|3:0||--streaming --lag 0"
  "5:2-w40-L0|5:2|--window 0.04|--streaming --lag 0"
)
out="$W/latency_tradeoff.csv"
tmp="$out.tmp"
echo "config,context,lag,seed,latency_ms,acc,grid_opening_r,ema_opening_r,ema_level_r" > "$tmp"
n=0
for spec in "${configs[@]}"; do
  IFS='|' read -r name context extra evalargs <<< "$spec"
  for seed in 1 2 3; do
    n=$((n + 1))
    printf '\r  latency trade-off: %s seed %d (%d of %d)   ' "$name" "$seed" "$n" $(( ${#configs[@]} * 3 )) >&2
    m="$W/lat_${name//:/_}_s$seed"
    # shellcheck disable=SC2086  # extra and evalargs are lists of flags
    "$CLI" train "$W/grid" --part train -o "$m.json" --context "$context" --seed "$seed" "${recipe[@]}" $extra --quiet > /dev/null
    # shellcheck disable=SC2086
    "$CLI" eval "$m.json" "$W/grid" --part test --json $evalargs > "${m}_grid.json"
    # shellcheck disable=SC2086
    "$CLI" eval "$m.json" "$W/grid" --part test --opening --json $evalargs > "${m}_grid_opening.json"
    for c in haskins mocha; do
      # shellcheck disable=SC2086
      "$CLI" eval "$m.json" "$W/$c" --opening --json $evalargs > "${m}_$c.json"
    done
    latency=$( [ -n "$evalargs" ] && field "${m}_grid.json" latency_ms || echo "" )
    lag=$( [ -n "$evalargs" ] && field "${m}_grid.json" lag_frames || echo "" )
    echo "$name,$context,$lag,$seed,$latency,$(field "${m}_grid.json" acc),$(field "${m}_grid_opening.json" opening_r),$(ema "${m}_haskins.json" "${m}_mocha.json")" >> "$tmp"
  done
done
echo >&2
mv "$tmp" "$out"
