#!/usr/bin/env bash
# Installs the Debian packages caustab needs to build, test and demo.
# As root it installs what is missing; otherwise it prints the apt-get line.
set -euo pipefail
packages=(
  build-essential pkg-config
  libfftw3-dev libpng-dev zlib1g-dev            # the library
  libopenexr-dev                                # EXR writer (OpenEXR core C API)
  libopenvdb-dev libboost-dev libtbb-dev        # VDB writer (the C++ shim)
  python3-numpy bc                              # test glue, the NumPy yardstick, bench arithmetic
  openexr python3-openimageio                   # independent EXR/PNG readers (exrheader, OpenImageIO)
  python3-openvdb libopenvdb-tools              # independent VDB readers (pyopenvdb, vdb_print, vdb_render)
  povray                                        # POV-Ray reads the df3 and renders the scenes
  ffmpeg                                        # make render ANIM=1: assembles the loop (MP4)
  blender                                       # make render-blender and its tests (Cycles, headless)
  gnuplot-nox                                   # scripts/plot.sh: slice maps and focusing curves
  valgrind                                      # make leakcheck
  strace                                        # tests/cli.sh: the huge-page re-exec, counted
  openmpi-bin libopenmpi-dev                    # make mpi: build/caustab-mpi and its tests (the ordinary build needs no MPI)
)
# `setup.sh fuzz` (make fuzz): clang and its sanitizer and libFuzzer runtime
[ "${1:-}" = fuzz ] && packages+=(clang libclang-rt-14-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
if [ "$(id -u)" -ne 0 ]; then
  echo "caustab needs: sudo apt-get install -y ${missing[*]}" >&2
  exit 1
fi
echo "setup: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
