#!/usr/bin/env bash
# scripts/check_layers.sh: the library's folders are the pipeline's
# stages, and a file includes only from its own stage or one below it --
# no include runs up, so no two stages can include each other. Prints each
# include that runs up and "layers: N includes, M run up"; exit 1 if any.
# The order, from the bottom (as docs/HACKING.md draws it):
set -u
cd "$(dirname "$0")/.."
order=(core read surface screen filter propagate stack vdb io tools job)
rank() { local i; for i in "${!order[@]}"; do [ "${order[$i]}" = "$1" ] && { echo "$i"; return; }; done; echo -1; }
n=0 up=0
for f in src/lib/*/*.[ch] src/lib/*/*.cc; do
  stage=${f#src/lib/}; stage=${stage%%/*}
  r=$(rank "$stage")
  [ "$r" -lt 0 ] && { echo "layers: $f: stage '$stage' is not in the order"; up=$((up + 1)); continue; }
  while read -r inc; do
    n=$((n + 1))
    dir=${inc%%/*}
    [ "$dir" = "$inc" ] && continue   # beside it, in its own folder
    [ "$dir" = caustab ] && continue  # the public headers: below every stage
    s=$(rank "$dir")
    if [ "$s" -lt 0 ] || [ "$s" -gt "$r" ]; then echo "layers: $f includes $inc, above its stage"; up=$((up + 1)); fi
  done < <(sed -n 's/^#include "\([^"]*\)".*/\1/p' "$f")
done
echo "layers: $n includes, $up run up"
[ "$up" -eq 0 ]
