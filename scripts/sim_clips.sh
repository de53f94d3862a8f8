# sim_clips ACTION SESSION.bvh...: sets `examples` to the sessions' clips of ACTION (from
# their .labels.tsv, as `kinedex sim` writes them) and `negatives` to --negative CLIP for
# every other action's clip. Sourced by demo-run.sh and serve-demo.sh.
sim_clips() {
  local action="$1" session a start end
  shift
  examples=() negatives=()
  for session in "$@"; do
    while IFS=$'\t' read -r a start end _; do
      [ "$a" = action ] && continue
      if [ "$a" = "$action" ]; then examples+=("$session@$start:$end")
      else negatives+=(--negative "$session@$start:$end"); fi
    done < "${session%.bvh}.labels.tsv"
  done
}
