#!/usr/bin/env bash
# The demo itself (scripts/demo.sh builds first): everything comes from sim/, nothing from
# outside the repository.
set -euo pipefail
kinedex="$1"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

echo "== 1. A synthetic performer: 60 s of labelled actions (kinedex sim)"
"$kinedex" sim -o "$work/session.bvh" --seconds 60 --seed 7
column -t "$work/session.labels.tsv" | head -8

echo
echo "== 2. Its relational features and F-segments (kinedex features; picture in demo-features.png)"
"$kinedex" features "$work/session.bvh" --png demo-features.png | head -4

echo
echo "== 3. A library of four more performers, indexed (kinedex index)"
for seed in 11 12 13 14; do "$kinedex" sim -o "$work/lib_$seed.bvh" --seconds 45 --seed "$seed" >/dev/null; done
"$kinedex" index -o "$work/library.kdx" "$work"/lib_*.bvh

echo
echo "== 4. Every squat, found by example: the first squat of the session, knees only (kinedex query)"
read -r start end < <(awk -F'\t' '$1=="squat"{print $2, $3; exit}' "$work/session.labels.tsv")
"$kinedex" query "$work/library.kdx" --example "$work/session.bvh@$start:$end" \
  --features rknee_bent,lknee_bent,torso_bent --limit 8 | sed "s|$work/||g"
echo
echo "   where the library's squats really are:"
for f in "$work"/lib_*.labels.tsv; do
  awk -F'\t' -v f="$(basename "$f" .labels.tsv).bvh" '$1=="squat"{printf "   %s@%s:%s\n", f, $2, $3}' "$f"
done
