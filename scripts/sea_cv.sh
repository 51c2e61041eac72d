#!/usr/bin/env bash
# scripts/sea_cv.sh [DIR]: the coefficient of variation against depth under
# --preset sea (Elfouhaily's sea, 8 m tile, N 1024, the sun 60 degrees high),
# for the three waters and none (each with the sky that follows it) and for
# winds of 3, 5 and 10 m/s in coastal water under a clear sky: one table
# line a build (Markdown), as docs/BENCHMARKS.md shows them; the tables
# stay in DIR (NAME.npy) and DIR/sea_cv_waters.png, DIR/sea_cv_winds.png
# plot them (scripts/plot.sh --cv).
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
ct=$here/build/caustab
d=${1:-$(mktemp -d)}
mkdir -p "$d"
depths=0.5,1,2,3,4,6,8,10
row() {  # label, file name, build options...
  local label=$1 name=$2; shift 2
  "$ct" build --quiet --preset sea --sun-elevation 60 --depths "$depths" "$@" -o "$d/$name.npy"
  "$ct" focus "$d/$name.npy" --json | /usr/bin/python3 -c "
import json, sys
rows = json.load(sys.stdin)['rows']
print('| %s | ' % sys.argv[1] + ' | '.join('%.3f' % r['cv'] for r in rows) + ' |')" "$label"
}
echo "| build | $(echo $depths | sed 's/,/ | /g') |"
echo "|---|$(echo $depths | sed 's/[^,]*/---/g; s/,/|/g')|"
row "no water, no sky" "no water, no sky" --water none
row "clear" clear --water clear
row "coastal (the preset)" coastal --water coastal
row "turbid" turbid --water turbid
for u in 3 5 10; do row "coastal, wind $u m/s" "coastal, wind $u m per s" --wind "$u"; done
bash "$here/scripts/plot.sh" --cv "$d/sea_cv_waters.png" "$d/no water, no sky.npy" "$d/clear.npy" "$d/coastal.npy" \
  "$d/turbid.npy" >&2
bash "$here/scripts/plot.sh" --cv "$d/sea_cv_winds.png" "$d/coastal, wind 3 m per s.npy" "$d/coastal, wind 5 m per s.npy" \
  "$d/coastal, wind 10 m per s.npy" >&2
