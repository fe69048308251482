#!/usr/bin/env bash
# Measures `corpus import video --landmarks mesh` against the face-api landmarks on the GRID
# s1 clips with video (docs/tracking.md, "Against face-api on GRID s1"): the per-clip
# inner-lip opening r, then the shipped recipe (tools/make_model.sh's flags) trained on the
# mesh corpus and on the face-api corpus of the same clips, over 5 train/test splits
# (--every 5 --offset 0..4, every clip tested once), each model scored on both kinds of marks
# (pooled ACC and lip-opening r, means over the splits). About 8 min on 2 cores.
# Environment: GRID (../shared/data/grid_s1), WORK (build/mesh-agreement), CLI (build/native/tools/avhmm).
set -euo pipefail
cd "$(dirname "$0")/../.."
GRID=${GRID:-../shared/data/grid_s1}
WORK=${WORK:-build/mesh-agreement}
CLI=${CLI:-build/native/tools/avhmm}
if [ ! -d "$GRID/video" ]; then
  echo "grid_agreement: $GRID/video is missing (the GRID s1 videos, ../shared/data/grid_s1)" >&2
  exit 2
fi
mkdir -p "$WORK"
ids=$(ls "$GRID/video" | sed -n 's/\.mpg$//p' | paste -sd, -)
"$CLI" corpus import video --landmarks mesh "$GRID/video" -o "$WORK/mesh" --keep-landmarks "$WORK/landmarks" --force --quiet
"$CLI" corpus import grid "$GRID" --ids "$ids" -o "$WORK/face_api" --force 2> /dev/null
echo "inner-lip opening r per clip (mesh |v14 - v13| vs face-api |p66 - p62|):"
node tools/track/lip_opening_r.mjs "$WORK/landmarks" "$GRID/landmarks68" | tail -1
recipe=(--states 8 --mixtures 2 --covariance full --context 3 --components 2 --c0 --adapt-seconds 2 --smoothing 1
        --augment-warp 0.9,1.1 --seed 3 --iterations 20 --kernel portable --quiet)
for offset in 0 1 2 3 4; do
  for trained in mesh face_api; do
    "$CLI" train "$WORK/$trained" --part train --every 5 --offset "$offset" -o "$WORK/$trained.$offset.json" "${recipe[@]}" > /dev/null
    for tested in face_api mesh; do
      split=(--part test --every 5 --offset "$offset")
      acc=$("$CLI" eval "$WORK/$trained.$offset.json" "$WORK/$tested" "${split[@]}" | awk '/^pooled/ {print $5}')
      r=$("$CLI" eval "$WORK/$trained.$offset.json" "$WORK/$tested" "${split[@]}" --opening | awk '/^mean over/ {print $5}')
      echo "$trained $tested $acc $r"
    done
  done
done | awk '{k = sprintf("trained on %-8s tested on %-8s marks:", $1, $2); acc[k] += $3; r[k] += $4; n[k]++}
  END {for (k in acc) printf "%s ACC %.3f, lip-opening r %.3f (%d splits)\n", k, acc[k] / n[k], r[k] / n[k], n[k]}' | sort
