#!/usr/bin/env bash
# scripts/same_tables.sh OLD_CAUSTAB NEW_CAUSTAB [WORKDIR]: whether two
# builds of the program write the same tables -- for a change that must not
# change them (a reorganization, a speed-up that claims bit for bit).
# Builds the same set with each (every propagator -- beam, ray, asm,
# fresnel, stam96 -- overhead and at 50 / 30 degrees, mono and rgb, a still
# and a 3-frame loop, with and without --out-size, to every format, the
# surface too; and vertical slices of beam, ray and asm along x and y),
# then compares every file byte for byte: a .vdb past its random UUID, a
# PNG past its text chunks (counted apart: its pixels and other chunks must
# match), a frame list past the sizes and CRC-32s of the files it lists
# (those are compared themselves). Prints the files that differ and
# "N files compared, M differ"; exit 1 if any does.
set -u
OLD=$1 NEW=$2 W=${3:-$(mktemp -d)}
export CAUSTAB_WISDOM=  # the same FFTW plans in both (estimate, no wisdom)
build_set() {
  local ct=$1 out=$2 i=0
  for prop in "--propagator beam --rays 1" "--propagator ray" "--propagator asm" "--propagator fresnel" "--preset stam96"; do
    for sun in "" "--sun-elevation 50 --sun-azimuth 30"; do
      for ch in mono rgb; do
        for anim in "" "--loop 4 --frames 3"; do
          for os in "" "--out-size 32"; do
            i=$((i + 1)); d="$out/c$i"; mkdir -p "$d"
            # shellcheck disable=SC2086
            "$ct" build $prop $sun --channels $ch $anim $os --size 64 --depths 0.1:1.2:4 --fft-effort estimate \
              --threads 2 --quiet --surface-out "$d/s.npy" -o "$d/t.npy" -o "$d/e.exr" -o "$d/d.df3" -o "$d/p.png" \
              -o "$d/v.vdb" > "$d/log" 2>&1 || echo "$ct: c$i failed: $(tail -1 "$d/log")" >&2
          done
        done
      done
    done
  done
  for prop in beam ray asm; do
    for sun in "" "--sun-elevation 50 --sun-azimuth 30"; do
      for line in "--y 0.3" "--x 0.55"; do
        i=$((i + 1)); d="$out/s$i"; mkdir -p "$d"
        # shellcheck disable=SC2086
        "$ct" slice --propagator $prop $sun $line --size 64 --depths 0:2:21 --fft-effort estimate --quiet \
          -o "$d/l.npy" -o "$d/m.exr" -o "$d/q.png" > "$d/log" 2>&1 || echo "$ct: s$i failed: $(tail -1 "$d/log")" >&2
      done
    done
  done
}
rm -rf "$W/old" "$W/new"
build_set "$OLD" "$W/old"
build_set "$NEW" "$W/new"
# a PNG's chunks but its text (tEXt, iTXt, zTXt), as hex: what it holds of the table
png_chunks() {
  /usr/bin/python3 -c '
import struct, sys
d = open(sys.argv[1], "rb").read(); i = 8
while i < len(d):
    n, t = struct.unpack(">I4s", d[i:i + 8])
    if t not in (b"tEXt", b"iTXt", b"zTXt"): print(t.decode(), d[i + 8:i + 8 + n].hex())
    i += 12 + n' "$1"
}
n=0 bad=0 text=0
diff <(cd "$W/old" && find . -type f ! -name log | sort) <(cd "$W/new" && find . -type f ! -name log | sort) || bad=1
while read -r f; do
  n=$((n + 1))
  cmp -s "$W/old/$f" "$W/new/$f" && continue
  if [[ $f == *.vdb ]]; then  # the grid's UUID: 36 bytes in one run
    read -r count span < <(cmp -l "$W/old/$f" "$W/new/$f" | awk 'NR == 1 {a = $1} {b = $1} END {print NR, b - a}')
    [ "$count" -le 36 ] && [ "$span" -lt 36 ] && continue
  fi
  if [[ $f == *.vdb.frames || $f == *.png.frames ]]; then  # sizes and CRC-32s: the files themselves are compared
    cmp -s <(awk '$1 == "file" {$2 = $3 = "-"} {print}' "$W/old/$f") <(awk '$1 == "file" {$2 = $3 = "-"} {print}' "$W/new/$f") && continue
  fi
  if [[ $f == *.png ]] && cmp -s <(png_chunks "$W/old/$f") <(png_chunks "$W/new/$f"); then
    text=$((text + 1)); continue  # the same pixels and chunks; only what its text says changed
  fi
  echo "differs: $f"; bad=$((bad + 1))
done < <(cd "$W/old" && find . -type f ! -name log | sort)
echo "$n files compared, $bad differ ($W)$([ "$text" -gt 0 ] && echo "; $text PNGs differ in their text chunks only")"
[ "$bad" -eq 0 ]
