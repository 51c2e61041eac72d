#!/usr/bin/env bash
# make gallery: the images of docs/gallery/, all from this tree, one command:
#   pool.png, underwater.png     POV-Ray (make render, 1280 x 720, QUALITY=final)
#   blender_underwater.png       Blender / Cycles (make render-blender, 1280 x 720)
#   slice_xz.png, slice_xz_focus.png   a vertical slice of open water under an
#                                oblique sun (caustab slice + scripts/plot.sh)
#   contact_sheet.png            the pool's depth stack 0 .. 2 m, Figure 1 style
#   mpi_sheet_frame3.png         frame 3 of a 4-frame loop built by 2 MPI ranks
#                                (build/caustab-mpi; rank 1 built it)
# Work files go to out/gallery; the PNGs are copied into docs/gallery.
set -euo pipefail
cd "$(dirname "$0")/.."
CT=$PWD/build/caustab
work=out/gallery
dest=docs/gallery
mkdir -p "$work" "$dest"
OUT=$work WIDTH=1280 HEIGHT=720 QUALITY=final bash scripts/render.sh
OUT=$work WIDTH=1280 HEIGHT=720 bash scripts/render_blender.sh
$CT slice --quiet --preset sea --depths 0:6:241 --y 2 --sun-elevation 50 --sun-azimuth 0 -o "$work/slice_xz.npy"
bash scripts/plot.sh "$work/slice_xz.npy" "$work/slice_xz"
$CT build --quiet --preset pool --size 512 --tile 2 --depths 0:2:12 --png-percentile 99.8 -o "$work/sheet.png"
cp "$work/pool.png" "$work/underwater.png" "$work/blender_underwater.png" "$work/slice_xz.png" \
   "$work/slice_xz_focus.png" "$dest/"
cp "$work/sheet.sheet.png" "$dest/contact_sheet.png"
mpirun --allow-run-as-root -n 2 --bind-to none build/caustab-mpi build --quiet --preset pool --size 512 \
  --depths 0.5:2:4 --loop 2 --frames 4 --threads 1 --png-sheet yes -o "$work/anim.png"
cp "$work/anim.sheet.0003.png" "$dest/mpi_sheet_frame3.png"
ls -la "$dest"
