#!/usr/bin/env bash
# scripts/bench_water.sh [OUT.csv]: what the sea's water and sky cost a
# slice: the default beam with the sun's disk, one thread, .npy on /dev/shm,
# builds with --water coastal --sky clear and without, run in turn (A B A B
# ...), the build's own compute time a slice (its summary), medians.
#   N = 512, 1024: the 41 default depths 0 .. 2 m, and each of 0.05, 0.5, 1,
#   2, 5 and 10 m alone (41 slices at that depth, 1 mm apart);
#   N = 4096: the 41 default depths (fewer runs: a run is ~30 s).
# QUICK=1: N = 512 only. Prints and writes n,depths,none_ms,water_sky_ms,extra.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/bench/water.csv}
mkdir -p "$(dirname "$out")"
shm=$(mktemp -d /dev/shm/caustab-water.XXXXXX 2>/dev/null || mktemp -d)
trap 'rm -rf "$shm"' EXIT
ms() {  # the compute time a slice of one build
  ./build/caustab build --threads 1 "$@" -o "$shm/t.npy" 2>&1 | sed -n 's/.*compute [0-9.]* s = \([0-9.]*\) ms\/slice.*/\1/p'
}
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
row() {  # N RUNS LABEL DEPTH-ARGS...
  local n=$1 runs=$2 label=$3 a b
  shift 3
  ms --size "$n" "$@" >/dev/null  # wisdom, page cache
  : >"$shm/a" && : >"$shm/b"
  for _ in $(seq "$runs"); do
    ms --size "$n" "$@" >>"$shm/a"
    ms --size "$n" "$@" --water coastal --sky clear >>"$shm/b"
  done
  a=$(median <"$shm/a") b=$(median <"$shm/b")
  echo "$n,$label,$a,$b,$(echo "$b / $a - 1" | bc -l | xargs printf %+.3f)"
}
sizes="512 1024"
[ "${QUICK:-0}" = 1 ] && sizes=512
{
  echo "n,depths,none_ms,water_sky_ms,extra"
  for n in $sizes; do
    row "$n" 7 "default 0..2 m (41)"
    for z in 0.05 0.5 1 2 5 10; do
      row "$n" 5 "$z m" --depths "$z:$(echo "$z + 0.04" | bc -l):41"
    done
  done
  [ "${QUICK:-0}" = 1 ] || row 4096 3 "default 0..2 m (41)"
} | tee "$out"
