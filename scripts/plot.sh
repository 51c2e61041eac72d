#!/usr/bin/env bash
# scripts/plot.sh FILE.npy [OUT]: labelled plots with gnuplot (pngcairo).
#   a slice (caustab slice, [depth][x]): OUT.png, the x-z intensity map --
#     x in meters across, depth in meters downward, a colour scale;
#   a slice or a table: OUT_focus.png, the focusing curves -- the maximum
#     intensity and the scintillation index S^2 = var(I)/<I>^2 against depth
#     (caustab focus), the first focus marked.
# OUT defaults to FILE.plot (FILE.plot.png, FILE.plot_focus.png: never a
# name the program writes, so no plot overwrites an output). Reads FILE.json
# (the sidecar).
# scripts/plot.sh --cv OUT.png [--aperture D] TABLE.npy...: the coefficient
#   of variation (std / mean) against depth, log-log, several tables (and
#   each channel of a table of channels) on one plot, as caustab focus
#   computes it (through a disk collector of diameter D m with --aperture).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)

cv_plot() {
  local png=$1 aperture=() plots=""
  shift
  if [ "${1:-}" = "--aperture" ]; then aperture=(--aperture "$2"); shift 2; fi
  [ $# -ge 1 ] || { echo "plot: --cv OUT.png [--aperture D] TABLE.npy...: no tables" >&2; exit 2; }
  command -v gnuplot >/dev/null || { echo "plot: gnuplot is not installed (apt-get install gnuplot-nox)" >&2; exit 1; }
  cv_tmp=$(mktemp -d)
  trap 'rm -rf "$cv_tmp"' EXIT
  local tmp=$cv_tmp
  local i=0 csv names channels c
  for npy in "$@"; do
    i=$((i + 1)); csv="$tmp/$i.csv"
    "$here/build/caustab" focus "${aperture[@]}" "$npy" >"$csv" 2>/dev/null ||
      { echo "plot: caustab focus $npy failed: $("$here/build/caustab" focus "${aperture[@]}" "$npy" 2>&1 >/dev/null | head -1)" >&2; exit 2; }
    names=$(sed -n 's/.*"channels": \[\(.*\)\],*$/\1/p' "${npy%.npy}.json" 2>/dev/null | grep -o '"name": "[^"]*"' |
            sed 's/"name": "\(.*\)"/\1/' || true)
    if head -1 "$csv" | grep -q ',channel$'; then
      channels=$(echo "$names" | wc -l); c=0
      for name in $names; do
        awk -F, -v c="$c" 'NR > 1 && $NF == c' "$csv" >"$tmp/$i.$c.csv"
        plots="$plots${plots:+, }\"$tmp/$i.$c.csv\" using 1:5 with linespoints lw 2 title \"$(basename "$npy" .npy) $name\""
        c=$((c + 1))
      done
      [ "$c" -eq "$channels" ] || { echo "plot: $npy: its channels are not in its sidecar" >&2; exit 2; }
    else
      plots="$plots${plots:+, }\"$csv\" using 1:5 skip 1 with linespoints lw 2 title \"$(basename "$npy" .npy)\""
    fi
  done
  gnuplot <<EOT
set terminal pngcairo size 900,560 font ",11"
set output "$png"
set datafile separator ","
set logscale xy
set format xy "%g"
set key bottom left noenhanced
set grid xtics ytics mxtics mytics
set xlabel "depth below the water surface [m]"
set ylabel "coefficient of variation of the irradiance (std / mean)"
set title "The flicker with depth${aperture[1]:+, through a ${aperture[1]} m collector}" noenhanced
plot $plots
EOT
  echo "plot: $png"
}
if [ "${1:-}" = "--cv" ]; then
  [ $# -ge 3 ] || { echo "plot: --cv OUT.png [--aperture D] TABLE.npy..." >&2; exit 2; }
  shift
  cv_plot "$@"
  exit 0
fi
npy=$1
out=${2:-${npy%.npy}.plot}
json=${npy%.npy}.json
[ -f "$npy" ] || { echo "plot: $npy: no such file" >&2; exit 2; }
[ -f "$json" ] || { echo "plot: $json: no sidecar beside $npy (made by caustab build/slice)" >&2; exit 2; }
command -v gnuplot >/dev/null || { echo "plot: gnuplot is not installed (apt-get install gnuplot-nox)" >&2; exit 1; }

num() { sed -n "s/.*\"$1\": \([-0-9.eE+]*\).*/\1/p" "$json" | head -1; }
layout=$(sed -n 's/.*"layout": "\([^"]*\)".*/\1/p' "$json")
depths=$(sed -n 's/.*"depths": \[\([^]]*\)\].*/\1/p' "$json" | tr -d ' ')
z0=${depths%%,*}
z1=${depths##*,}
count=$(echo "$depths" | tr ',' '\n' | wc -l)

"$here/build/caustab" focus "$npy" >"$out.focus.csv" 2>/dev/null
ff=$("$here/build/caustab" focus "$npy" --json | sed -n 's/.*"first_focus_m": \([-0-9.eE+]*\).*/\1/p')
mark=""
[ -n "$ff" ] && mark="set arrow from $ff, graph 0 to $ff, graph 1 nohead dt 3 lw 2 lc rgb \"#c03030\"
set label \"first focus $(printf %.3g "$ff") m\" at $ff, graph 0.95 offset 0.5,0 tc rgb \"#c03030\""
# a slice's line: "line": {"along": "x", "y": 0.5}
# (the sidecar keeps every digit: 0.29999999999999999 is the 0.3 given; %g prints that)
where=$(sed -n 's/.*"line": {"along": "\(.\)", "\(.\)": \([-0-9.eE+]*\)}.*/\1 \2 \3/p' "$json" |
        { read -r along at pos && printf ' along %s at %s = %g m' "$along" "$at" "$pos"; })
gnuplot <<EOT
set terminal pngcairo size 900,500 font ",11"
set output "${out}_focus.png"
set datafile separator ","
set key top left
set xlabel "depth below the water surface [m]"
set ylabel "maximum intensity (incident = 1)"
set y2label "scintillation index var(I) / <I>^2"
set ytics nomirror
set y2tics
set y2range [0:*]
set yrange [0:*]
set grid
$mark
set title "Focusing with depth: $(basename "$npy")$where" noenhanced
plot "$out.focus.csv" using 1:3 skip 1 with lines lw 2 title "max I" axes x1y1, \
     "" using 1:4 skip 1 with lines lw 2 dt 2 title "S^2" axes x1y2
EOT
echo "plot: ${out}_focus.png"

case "$layout" in
"[depth][x]"|"[depth][y]") ;;
*) exit 0 ;;  # a table: the curves only
esac
n=$(num n)
tile=$(num tile)
dx=$(num dx)
dtype=$(sed -n 's/.*"dtype": "<f\([48]\)".*/\1/p' "$json")
fmt=$([ "$dtype" = 8 ] && echo "%double" || echo "%float")
hl=$(od -An -tu2 -j8 -N2 "$npy" | tr -d ' ')
along=$([ "$layout" = "[depth][x]" ] && echo x || echo y)
dz=$(echo "if ($count > 1) ($z1 - $z0) / ($count - 1) else 1" | bc -l)
gnuplot <<EOT
set terminal pngcairo size 1000,560 font ",11"
set output "$out.png"
set title "Caustic intensity in a vertical slice$where: $(basename "$npy")" noenhanced
set xlabel "$along [m]"
set ylabel "depth below the water surface [m]"
set cblabel "intensity (incident = 1)"
set xrange [0:$tile]
set yrange [$z1:$z0]
set palette defined (0 "black", 1 "#103060", 2.5 "#2080c0", 5 "#a0e0ff", 10 "white")
set cbrange [0:*]
plot "$npy" binary skip=$((10 + hl)) array=($n,$count) format="$fmt" dx=$dx dy=$dz origin=(0,$z0) with image notitle
EOT
echo "plot: $out.png"
