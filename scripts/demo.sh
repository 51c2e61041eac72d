#!/usr/bin/env bash
# make demo: the main job on the default scene -- the pool-like ripple
# surface on a 1 m tile, 41 depths from 0 to 2 m -- written into out/.
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p out
./build/caustab build --depths 0:2:41 -o out/pool.npy
./build/caustab build --size 256 --depths 0.1:1:10 --loop 2 --frames 8 --quiet -o out/pool_loop.npy
echo "demo: out/pool.npy (41 x 512 x 512, sidecar out/pool.json), out/pool_loop.npy (8 frames)"
