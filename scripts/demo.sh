#!/usr/bin/env bash
# make demo: the main job on the default scene -- the pool-like ripple
# surface on a 1 m tile, 41 depths from 0 to 2 m -- written into out/ in
# every format, and a short looping animation.
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p out/exr out/png
./build/caustab build --depths 0:2:41 -o out/pool.npy -o out/exr/pool.exr \
  -o out/pool.df3 -o out/png/pool.png
# the volume with cubic voxels (dz = dx = 1/128 m: 128^2 x 129 depths to 1 m),
# which OpenVDB's own vdb_render traces as it comes (it refuses others)
./build/caustab build --out-size 128 --depths 0:1:129 --quiet -o out/pool.vdb
rendered=""
if command -v vdb_render >/dev/null; then
  vdb_render out/pool.vdb out/pool_vdb.png -res 640x480 -translate 0.5,-1.6,0.5 -lookat 0.5,0.5,0.5 -up 0,0,-1 \
    -absorb 0.002,0.002,0.002 -scatter 0.01,0.01,0.01 -gain 1
  rendered="      out/pool_vdb.png               vdb_render's picture of it (a side view: the shafts under the surface)"
fi
./build/caustab build --size 256 --depths 0.1:1:10 --loop 2 --frames 8 --quiet -o out/pool_loop.npy
cat <<EOT
demo: out/pool.npy + out/pool.json   the table, 41 x 512 x 512 float32, and its parameters
      out/pool.vdb                   OpenVDB fog volume "density", cubic voxels of 1/128 m to 1 m
${rendered}
      out/exr/pool.dNNNN.exr         one EXR slice per depth
      out/pool.df3 + out/pool.inc    POV-Ray density file and its include
      out/png/pool.sheet.png         contact sheet (slices: out/png/pool.dNNNN.png)
      out/pool_loop.npy              8 frames of an exact 2 s loop, 10 depths, 256^2
EOT
