#!/usr/bin/env bash
# The web pages with a sim performer: three teaching performers' patterns (five actions),
# an index of their sessions, and a new performer looping live (scripts/demo.sh builds).
#   scripts/serve-demo.sh [PORT]       then open http://127.0.0.1:PORT/live.html
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/sim_clips.sh"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
kinedex="${KINEDEX_BUILD_DIR:-$root/build}/bin/kinedex"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
for seed in 1 2 3; do "$kinedex" sim -o "teach_$seed.bvh" --seconds 40 --seed "$seed" >/dev/null; done
for action in squat jump kick_left wave clap; do
  sim_clips "$action" teach_{1,2,3}.bvh
  "$kinedex" learn -o "$action.json" --name "$action" "${examples[@]}" "${negatives[@]}" >/dev/null
done
"$kinedex" sim -o show.bvh --seconds 120 --seed 99 >/dev/null
"$kinedex" index -o library.kdx teach_1.bvh teach_2.bvh teach_3.bvh show.bvh >/dev/null
exec "$kinedex" serve --port "${1:-8080}" --device sim:show.bvh --loop --index library.kdx \
  --patterns squat.json jump.json kick_left.json wave.json clap.json
