#!/usr/bin/env bash
# The demo itself (scripts/demo.sh builds first): everything comes from sim/, nothing from
# outside the repository.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/sim_clips.sh"
kinedex="$1"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

echo "== 1. Three synthetic performers act out labelled actions (kinedex sim)"
for seed in 1 2 3; do "$kinedex" sim -o "$work/teach_$seed.bvh" --seconds 40 --seed "$seed"; done

echo
echo "== 2. Patterns learned from their examples (kinedex learn), other actions as negatives"
for action in squat jump kick_left wave clap; do
  sim_clips "$action" "$work"/teach_{1,2,3}.bvh
  "$kinedex" learn -o "$work/$action.json" --name "$action" "${examples[@]}" "${negatives[@]}" | cut -c1-110
  if [ "$action" = squat ]; then squat_examples=("${examples[@]}") squat_negatives=("${negatives[@]}"); fi
done
echo "   and a segment pattern: the F-segments of the lower body that the three performers' squats share"
echo "   (kinedex learn --kind segments)"
"$kinedex" learn --kind segments --set lower -o "$work/squat_segments.json" --name squat_segments \
  "${squat_examples[@]}" "${squat_negatives[@]}" | sed "s|$work/||g" | fold -s -w 110 | sed '2,$s/^/     /'
patterns=("$work"/{squat,jump,kick_left,wave,clap,squat_segments}.json)

echo
echo "== 3. A new performer, live: 30 s replayed at 3x real time through the pipeline (kinedex replay)"
"$kinedex" sim -o "$work/show.bvh" --seconds 30 --seed 99 >/dev/null
"$kinedex" replay "$work/show.bvh" --speed 3 --patterns "${patterns[@]}" | sed "s|$work/||g"
echo
echo "   what the performer really did:"
awk -F'\t' 'NR > 1 && $1 ~ /^(squat|jump|kick_left|wave|clap)$/ {printf "   %9.3f - %6.3f s  %s\n", $4, $5, $1}' "$work/show.labels.tsv"

echo
echo "== 4. The same patterns searched offline in an index (kinedex index, search): same frames"
"$kinedex" index -o "$work/show.kdx" "$work/show.bvh" >/dev/null
"$kinedex" search "$work/show.kdx" "${patterns[@]}" | sed "s|$work/||g"

echo
echo "== 5. The feature matrix of the new performer, drawn to demo-features.png (kinedex features)"
"$kinedex" features "$work/show.bvh" --png demo-features.png | head -4 | sed "s|$work/||g"
