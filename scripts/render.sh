#!/usr/bin/env bash
# make render: builds exactly the tables each scene reads, then renders both
# scenes (and a vdb_render view of the volume) into $OUT (out/render).
#   pool.pov        the floor slice at the scene's Floor_Depth, full resolution
#   underwater.pov  its floor slice, and the volume only over 0 .. Floor_Depth,
#                   at a coarse lateral resolution (--out-size, band-limited)
# Variables: FULL=1 (1920x1080; default preview 640x360), WIDTH/HEIGHT,
# FRAMES=F frames over the LOOP=T s loop (default 8 over 2 s), ANIM=1 renders
# every frame and assembles out/render/*.gif (ImageMagick) or *.mp4 (ffmpeg),
# SEED, OUT, SCENES (default "pool underwater"), EXTRA (more caustab flags).
set -euo pipefail
cd "$(dirname "$0")/.."
CT=$PWD/build/caustab
OUT=${OUT:-out/render}
tables=$OUT/tables
W=640 H=360
[ "${FULL:-0}" = 1 ] && W=1920 H=1080
W=${WIDTH:-$W} H=${HEIGHT:-$H}
LOOP=${LOOP:-2} FRAMES=${FRAMES:-8} SEED=${SEED:-1}
SCENES=${SCENES:-pool underwater}
mkdir -p "$tables"
anim=(--loop "$LOOP" --frames "$FRAMES" --seed "$SEED")
extra=(${EXTRA:-})

# a scene's own choice of floor depth: "#declare Floor_Depth = X;"
floor_depth() { sed -n 's/.*#declare Floor_Depth = \([0-9.]*\);.*/\1/p' "scenes/$1.pov" | head -1; }

timed() { local t0=$(date +%s.%N); "$@"; echo "$(echo "$(date +%s.%N) - $t0" | bc -l | xargs printf %.1f)"; }

build_tables() {
  case $1 in
  pool)
    $CT build --quiet "${anim[@]}" "${extra[@]}" --depth "$(floor_depth pool)" -o "$tables/pool_floor.exr" ;;
  underwater)
    local d; d=$(floor_depth underwater)
    $CT build --quiet "${anim[@]}" "${extra[@]}" --depth "$d" -o "$tables/uw_floor.exr"
    $CT build --quiet "${anim[@]}" "${extra[@]}" --depths "0:$d:40" --out-size 128 -o "$tables/uw_volume.df3" ;;
  esac
}

pov() {  # scene output [more povray options]
  local scene=$1 png=$2
  shift 2
  povray -D +I"scenes/$scene.pov" +O"$png" +W"$W" +H"$H" +A0.3 -GA +L"$tables" +Lscenes "$@" >"$OUT/$scene.log" 2>&1 ||
    { echo "render: POV-Ray failed on scenes/$scene.pov, see $OUT/$scene.log" >&2; tail -5 "$OUT/$scene.log" >&2; exit 1; }
}

for s in $SCENES; do
  t=$(timed build_tables "$s")
  r=$(timed pov "$s" "$OUT/$s.png")
  echo "render: $OUT/$s.png (${W}x$H) -- tables $t s, render $r s"
  if [ "${ANIM:-0}" = 1 ]; then
    mkdir -p "$OUT/frames"
    pov "$s" "$OUT/frames/$s.png" +KFI1 +KFF"$FRAMES" +KC
    if command -v convert >/dev/null && convert -version 2>/dev/null | grep -q ImageMagick; then
      convert -delay "$(echo "100 * $LOOP / $FRAMES" | bc)" -loop 0 "$OUT"/frames/"$s"*.png "$OUT/$s.gif" && echo "render: $OUT/$s.gif"
    elif command -v ffmpeg >/dev/null; then
      ffmpeg -loglevel error -y -framerate "$(echo "$FRAMES / $LOOP" | bc -l)" -pattern_type glob \
        -i "$OUT/frames/$s*.png" -pix_fmt yuv420p "$OUT/$s.mp4" && echo "render: $OUT/$s.mp4"
    else
      echo "render: frames in $OUT/frames (install imagemagick or ffmpeg to assemble them)"
    fi
  fi
done

# a second volume renderer: OpenVDB's vdb_render on the underwater volume
# (vdb_render needs cubic voxels: dz = dx = tile / 128)
if [[ " $SCENES " == *" underwater "* ]] && command -v vdb_render >/dev/null; then
  d=$(floor_depth underwater)
  n=$(echo "$d * 128 + 1" | bc | cut -d. -f1)
  $CT build --quiet --seed "$SEED" "${extra[@]}" --out-size 128 --depths "0:$(echo "($n - 1) / 128" | bc -l):$n" \
    -o "$tables/uw_volume.vdb"
  vdb_render "$tables/uw_volume.vdb" "$OUT/vdb_render.png" -res "$((W / 2))x$((H / 2))" -translate 0.5,-1.6,"$(echo "$d / 2" | bc -l)" \
    -lookat 0.5,0.5,"$(echo "$d / 2" | bc -l)" -up 0,0,-1 -light 0,0,-1,1,1,1 -absorb 0.01,0.01,0.01 \
    -scatter 0.1,0.1,0.1 -gain 1.0 && echo "render: $OUT/vdb_render.png (vdb_render, side view of the volume)"
fi
