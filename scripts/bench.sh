#!/usr/bin/env bash
# make bench: speed against the floor and against NumPy, into out/bench/.
#   slice.csv  per-slice time vs one bare single-precision FFTW inverse
#              transform of the same size (medians of alternating batches)
#   beam.csv   the default beam (sun's disk included) per slice at 0.15 .. 2.5 m
#              vs a wave slice, N = 512, one thread (issue 12's target: <= 10x)
#   numpy.csv  a whole 64-depth N = 512 build vs scripts/numpy_build.py
#   plan.csv   caustab plan's predicted time vs the build's wall time
#   error.csv  speed against error of every method, sun overhead and at 50 degrees
#   methods.csv whole builds of every method (default beam + sun), mono and rgb
#   water.csv  --water coastal --sky clear against none, per slice, by depth
#              and N (512, 1024, 4096: bench_water.sh)
#   outputs.csv, startup.csv, e2e.csv, refine.csv  whole processes: each output against
#              .npy, start-up, slice against build, threads, the refined
#              beam against --rays 1 (bench_e2e.py)
# QUICK=1 runs a reduced sweep.
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p out/bench
export CAUSTAB_WISDOM="${CAUSTAB_WISDOM-$HOME/.cache/caustab/fftw-wisdom}"
sizes="256 512 1024"
[ "${QUICK:-0}" = 1 ] && sizes="256 512"
echo "bench: per-slice time vs bare FFT (one thread), N = $sizes"
./build/bench_slice $sizes | tee out/bench/slice.csv
echo "bench: the beam per slice vs a wave slice (one thread), N = 512"
./build/bench_slice --beam 512 | tee out/bench/beam.csv

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
n=512
/usr/bin/python3 -c "
import numpy as np
rng = np.random.default_rng(1)
f = np.fft.fftfreq($n) * $n
kx, ky = np.meshgrid(f, f)
s = (rng.normal(size=($n, $n)) + 1j * rng.normal(size=($n, $n))) * np.exp(-(kx**2 + ky**2) / 800.0)
h = np.real(np.fft.ifft2(s)); np.save('$tmp/h.npy', np.ascontiguousarray(h / h.std() * 0.002))"
lam=0.001
runs=3
[ "${QUICK:-0}" = 1 ] && runs=1
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
timeit() { local s e; s=$(date +%s.%N); "$@" >/dev/null 2>&1; e=$(date +%s.%N); echo "$e - $s" | bc -l; }
ct() { ./build/caustab build --threads "$1" --heightmap "$tmp/h.npy" --depths 0.05:2:64 --propagator asm --sun 0 --wavelength $lam -o "$tmp/c.npy"; }
ct 1 >/dev/null 2>&1   # plans once, fills the wisdom cache
c=$(for i in $(seq $runs); do timeit ct 1; done | median)
c2=$(for i in $(seq $runs); do timeit ct 2; done | median)
p=$(for i in $(seq $runs); do timeit /usr/bin/python3 scripts/numpy_build.py "$tmp/h.npy" 1 $lam 0.05 2 64 "$tmp/p.npy"; done | median)
pc=$(/usr/bin/python3 scripts/numpy_build.py "$tmp/h.npy" 1 $lam 0.05 2 64 "$tmp/p.npy" | awk '/compute_seconds/ {print $2}')
sc=$(awk -F, '$1 == 512 && $2 == "float" && $3 == "asm" {print $5 * 64 / 1000}' out/bench/slice.csv)
err=$(/usr/bin/python3 -c "
import numpy as np; a = np.load('$tmp/c.npy').astype(float); b = np.load('$tmp/p.npy').astype(float)
print('%.3g' % (np.linalg.norm(a - b) / np.linalg.norm(b)))")
ratio() { echo "$1 / $2" | bc -l | xargs printf %.1f; }
{
  echo "what,n,depths,seconds,speedup_vs_numpy,rel_l2_vs_numpy"
  echo "numpy complex128 end to end,$n,64,$p,1,0"
  echo "caustab 1 thread end to end,$n,64,$c,$(ratio "$p" "$c"),$err"
  echo "caustab 2 threads end to end,$n,64,$c2,$(ratio "$p" "$c2"),$err"
  echo "numpy complex128 depth loop only,$n,64,$pc,1,0"
  echo "caustab 1 thread slices only (bench_slice x 64),$n,64,$sc,$(ratio "$pc" "$sc"),$err"
} | tee out/bench/numpy.csv

# caustab slice vs the full table for the same 256 depths, N = 512, one thread
echo "bench: caustab slice vs caustab build, N = 512, 256 depths, one thread"
sl() { ./build/caustab slice --threads 1 --propagator asm --sun 0 --y 0.30078125 --depths 0:2:256 -o "$tmp/sl.npy" 2>&1; }
tb() { ./build/caustab build --threads 1 --propagator asm --sun 0 --depths 0:2:256 -o "$tmp/tb.npy" 2>&1; }
tb >/dev/null
s_ms=$(for i in $(seq $runs); do sl | sed -n 's/.*; \([0-9.]*\) ms\/depth.*/\1/p'; done | median)
t_ms=$(for i in $(seq $runs); do tb | sed -n 's/.*compute [0-9.]* s = \([0-9.]*\) ms\/slice.*/\1/p'; done | median)
f_ms=$(awk -F, '$1 == 512 && $2 == "float" && $3 == "asm" {print $5}' out/bench/slice.csv)
e=$(/usr/bin/python3 -c "
import numpy as np; s = np.load('$tmp/sl.npy').astype(float); t = np.load('$tmp/tb.npy')[:, 154, :].astype(float)
print('%.3g' % (np.linalg.norm(s - t) / np.linalg.norm(t)))")
# the default (beam, the sun's disk): the slice draws of each depth only the rows its line needs;
# whole processes, one thread, against the table build it replaces
bs() { ./build/caustab slice --threads 1 --y 0.30078125 --depths 0:2:256 -o "$tmp/bs.npy"; }
bb() { ./build/caustab build --threads 1 --depths 0:2:256 -o "$tmp/bb.npy"; }
bs >/dev/null 2>&1; bb >/dev/null 2>&1  # wisdom, page cache
bs_ms=$(for i in $(seq $runs); do timeit bs; done | median | awk '{printf "%.4f", $1 * 1000 / 256}')
bb_ms=$(for i in $(seq $runs); do timeit bb; done | median | awk '{printf "%.4f", $1 * 1000 / 256}')
eb=$(/usr/bin/python3 -c "
import numpy as np; s = np.load('$tmp/bs.npy').astype(float); t = np.load('$tmp/bb.npy')[:, 154, :].astype(float)
print('%.3g' % (np.abs(s - t) / t.max(axis=1, keepdims=True)).max())")
{
  echo "what,n,depths,ms_per_depth,speedup,rel_l2_vs_table_row"
  echo "table build (compute + writing 1 MiB per slice),512,256,$t_ms,1,0"
  echo "table slices only (bench_slice),512,256,$f_ms,$(ratio "$t_ms" "$f_ms"),0"
  echo "caustab slice,512,256,$s_ms,$(ratio "$t_ms" "$s_ms"),$e"
  echo "caustab slice vs slices only,512,256,$s_ms,$(ratio "$f_ms" "$s_ms"),$e"
  echo "default beam: table build (whole process),512,256,$bb_ms,1,0"
  echo "default beam: caustab slice (whole process; error: max over the depths' peaks),512,256,$bs_ms,$(ratio "$bb_ms" "$bs_ms"),$eb"
} | tee out/bench/line.csv

echo "bench: the water's and the sky's cost a slice (scripts/bench_water.sh) -> out/bench/water.csv"
bash scripts/bench_water.sh out/bench/water.csv

echo "bench: whole processes end to end -> out/bench/outputs.csv, startup.csv, e2e.csv"
/usr/bin/python3 scripts/bench_e2e.py ./build/caustab out/bench $([ "${QUICK:-0}" = 1 ] && echo "3 --quick" || echo 5)

echo "bench: caustab plan's predicted time vs wall time, N = 384, 48 depths"
/usr/bin/python3 scripts/bench_plan.py ./build/caustab out/bench "$runs"

# speed against error: every method, N, precision, 1 and 2 threads, three references
echo "bench: speed against error (scripts/bench_error.c) -> out/bench/error.csv, error.png"
./build/bench_error $([ "${QUICK:-0}" = 1 ] && echo quick) >out/bench/error.csv
if command -v gnuplot >/dev/null; then
  for el in 90 50; do
    for ref in b c; do
      col=$([ $ref = b ] && echo 10 || echo 11)
      plots=""
      for m in asm_moravec asm_auto asm_auto_double fresnel_auto ray_1 ray_2 ray_4 beam_1 beam_2; do
        awk -F, -v m=$m -v el=$el '$1 == "ocean" && $2 == m && $5 == 1 && $6 == el && $7 == 0.8' out/bench/error.csv >"$tmp/$m.csv"
        plots="$plots \"$tmp/$m.csv\" using 8:$col with linespoints lw 2 title \"$m\","
      done
      name=out/bench/error_$ref$([ $el = 90 ] || echo _oblique).png
      gnuplot <<EOT
set terminal pngcairo size 900,600 font ",11" noenhanced
set output "$name"
set datafile separator ","
set logscale xy
set grid
set key outside right
set xlabel "seconds per slice, sun disk included, one thread (points: N = 128 .. 1024)"
set ylabel "relative L2 error at 0.8 m"
set title "Pool-like ocean, sun elevation $el: time against error vs reference ($ref: $([ $ref = b ] && echo converged fine-grid wave solution || echo sunlight: rays + sun disk))"
plot ${plots%,}
EOT
      echo "bench: $name"
    done
  done
fi

# whole builds of the default (beam + the sun's disk) and the other methods,
# mono and rgb: N = 512, 64 depths 0.05 .. 2.5 m, one thread, outputs on /dev/shm
echo "bench: whole builds by method, N = 512, 64 depths, one thread -> out/bench/methods.csv"
shm=$(mktemp -d /dev/shm/caustab-bench.XXXXXX 2>/dev/null || mktemp -d)
trap 'rm -rf "$tmp" "$shm"' EXIT
mb() { ./build/caustab build --threads 1 --depths 0.05:2.5:64 "$@" -o "$shm/m.npy" 2>&1 | sed -n 's/.* slices in \([0-9.]*\) s.*, \([0-9.]*\) s in all.*/\1 \2/p'; }
{
  echo "method,channels,compute_seconds,whole_seconds,ms_per_slice"
  for row in "default (beam + sun)|" "asm + sun|--propagator asm" "asm (Stam 96 preset)|--preset stam96" "ray 1 + sun|--propagator ray" \
             "ray 2 + sun|--propagator ray --rays 2" "beam 2 + sun|--rays 2" "default, elevation 50|--sun-elevation 50"; do
    name=${row%%|*} args=${row#*|}
    for ch in mono rgb; do
      mb $args --channels $ch >/dev/null  # wisdom, page cache
      r=$(for i in $(seq $runs); do mb $args --channels $ch; done | sort -g | awk '{a[NR]=$0} END {print a[int((NR+1)/2)]}')
      set -- $r
      echo "$name,$ch,$1,$2,$(echo "$1 * 1000 / 64" | bc -l | xargs printf %.2f)"
    done
  done
} | tee out/bench/methods.csv
