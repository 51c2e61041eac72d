#!/usr/bin/env bash
# make install into a fresh prefix (and DESTDIR staging), then, out of tree:
# scripts/example_table.c compiled with `pkg-config --cflags --libs caustab`
# against the installed shared library; its table equals the program's
# `caustab build --size 64 --depths 0.1,0.5,1`; the library exports only
# the public API (CT_API) and needs no C++ runtime; the installed program
# finds the installed OpenVDB module; make uninstall leaves nothing.
# Prints PASS/FAIL lines for tests/run.sh.
set -u
B=${B:-build}
root=$(cd "$(dirname "$0")/.." && pwd)
t=$(mktemp -d)
trap 'rm -rf "$t"' EXIT
pass() { echo "PASS $1"; }
fail() { echo "FAIL $1: $2"; }
check() { if eval "$2"; then pass "$1"; else fail "$1" "${3:-}"; fi; }

prefix=$t/prefix
make -s -C "$root" B="$B" install PREFIX="$prefix" > "$t/install.log" 2>&1
check "make install PREFIX=...: library, header, caustab.pc, program, module, man page, scenes in place" \
  '[ -x "$prefix/bin/caustab" ] && [ -f "$prefix/lib/libcaustab.a" ] && [ -L "$prefix/lib/libcaustab.so" ] &&
   [ -f "$prefix/include/caustab.h" ] && [ -f "$prefix/include/caustab/job.h" ] && [ -f "$prefix/lib/pkgconfig/caustab.pc" ] &&
   [ -f "$prefix/lib/caustab/libcaustab-vdb.so" ] && [ -f "$prefix/share/man/man1/caustab.1" ] &&
   [ -f "$prefix/share/caustab/scenes/pool.pov" ]' "$(tail -3 "$t/install.log")"

so=$(readlink -f "$prefix/lib/libcaustab.so")
soname=$(objdump -p "$so" | awk '/SONAME/ {print $2}')
check "libcaustab.so carries a versioned soname ($soname)" '[[ "$soname" =~ ^libcaustab\.so\.[0-9]+$ ]] && [ -e "$prefix/lib/$soname" ]'
check "ldd of libcaustab.so shows no C++ runtime (no libstdc++, OpenVDB or TBB)" \
  '! ldd "$so" | grep -q -E "stdc\+\+|openvdb|tbb"' "$(ldd "$so" | tr '\n' ' ')"
nm -D --defined-only "$so" | awk '{print $3}' | sort > "$t/exported"
cat "$root"/src/include/caustab/*.h | grep -o -E '^CT_API [^(]*\(' | grep -o -E '[a-z_0-9]+\($' | tr -d '(' | sort > "$t/public"
check "libcaustab.so exports exactly the CT_API declarations of caustab.h's parts ($(wc -l < "$t/public") functions)" \
  'cmp -s "$t/exported" "$t/public"' "$(diff "$t/exported" "$t/public" | head -5 | tr '\n' ' ')"

# the unstable plumbing is apart: not in caustab.h, and refused without CT_UNSTABLE_API
printf '#include <caustab.h>\nint main(void) { return (int)ct_job_slice_bytes(0); }\n' > "$t/plumb.c"
printf '#include <caustab/unstable.h>\nint main(void) { return 0; }\n' > "$t/unstable.c"
check "caustab.h declares none of caustab/unstable.h's plumbing; that header asks for CT_UNSTABLE_API" \
  '! cc -std=c11 -Werror -I"$prefix/include" -c "$t/plumb.c" -o "$t/plumb.o" 2>/dev/null &&
   cc -std=c11 -I"$prefix/include" -c "$t/unstable.c" -o "$t/u.o" 2>&1 | grep -q "define CT_UNSTABLE_API" &&
   cc -std=c11 -DCT_UNSTABLE_API -I"$prefix/include" -c "$t/unstable.c" -o "$t/u.o"'

cp "$root/scripts/example_table.c" "$t/"
export PKG_CONFIG_PATH=$prefix/lib/pkgconfig
flags=$(pkg-config --cflags --libs caustab)
(cd "$t" && cc -std=c11 -Wall -Wextra -Werror example_table.c $flags -o example_table) > "$t/cc.log" 2>&1
check "scripts/example_table.c builds out of tree with pkg-config --cflags --libs caustab ($flags)" \
  '[ -x "$t/example_table" ]' "$(head -3 "$t/cc.log")"
check "the example links the installed shared library" \
  'LD_LIBRARY_PATH=$prefix/lib ldd "$t/example_table" | grep -q "$prefix/lib/libcaustab.so"'
LD_LIBRARY_PATH=$prefix/lib "$t/example_table" "$t/example.npy" > /dev/null 2>&1
# a prefix the loader does not search: the README's rpath line runs as it is
(cd "$t" && cc -std=c11 example_table.c $flags -Wl,-rpath,"$(pkg-config --variable=libdir caustab)" -o example_rpath) \
  > "$t/cc2.log" 2>&1
check "built with the README's -Wl,-rpath line, the example runs from a custom prefix without LD_LIBRARY_PATH" \
  'env -u LD_LIBRARY_PATH "$t/example_rpath" "$t/example_rpath.npy" > /dev/null 2>&1 && [ -s "$t/example_rpath.npy" ]' \
  "$(head -3 "$t/cc2.log")"
"$prefix/bin/caustab" build --size 64 --depths 0.1,0.5,1 --quiet -o "$t/program.npy"
# FFTW_MEASURE picks among transform algorithms by timing them, so two
# processes without shared wisdom may round the sun disk's convolution
# differently (two runs of the program differ the same way): the parameters
# must match exactly, the values to float rounding
check "the example's table equals caustab build --size 64 --depths 0.1,0.5,1: the same sidecar, values to 1e-6" \
  'cmp -s "$t/example.json" "$t/program.json" && ${PYTHON:-/usr/bin/python3} -c "
import numpy as np, sys
a, b = np.load(sys.argv[1]), np.load(sys.argv[2])
sys.exit(0 if a.shape == b.shape == (3, 64, 64) and abs(a - b).max() <= 1e-6 * abs(b).max() else 1)" "$t/example.npy" "$t/program.npy"'
env -u CAUSTAB_VDB_MODULE "$prefix/bin/caustab" build --size 32 --depths 0.1,0.2 --quiet -o "$t/v.vdb" > "$t/vdb.log" 2>&1
check "the installed program finds the installed OpenVDB module (PREFIX/lib/caustab/)" '[ -s "$t/v.vdb" ]' "$(cat "$t/vdb.log")"
check "man caustab renders (docs/caustab.1)" 'man -l "$prefix/share/man/man1/caustab.1" 2>/dev/null | grep -q "caustab build"'

stage=$t/stage
make -s -C "$root" B="$B" install PREFIX=/opt/caustab DESTDIR="$stage" > /dev/null 2>&1
check "DESTDIR stages under DESTDIR/PREFIX, the .pc naming PREFIX" \
  '[ -x "$stage/opt/caustab/bin/caustab" ] && grep -q "^prefix=/opt/caustab$" "$stage/opt/caustab/lib/pkgconfig/caustab.pc"'
make -s -C "$root" B="$B" uninstall PREFIX="$prefix" > /dev/null 2>&1
left=$(find "$prefix" -type f -o -type l | head -5)
check "make uninstall removes every installed file" '[ -z "$left" ]' "$left"
