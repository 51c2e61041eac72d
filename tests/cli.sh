#!/usr/bin/env bash
# The command-line contract: every bad input exits with the documented
# code and one line naming the flag or file and what is accepted, and
# nothing (not even a temporary) is left at the output path; good runs
# are bitwise identical for any --threads.
set -u
cd "$(dirname "$0")/.."
CT="${CAUSTAB:-$PWD/build/caustab}"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
PY=/usr/bin/python3

pass() { echo "PASS $1"; }
fail() { echo "FAIL $1: $2"; }
# checks that cannot run here: SKIP, or FAIL under CI (tests/pycheck.py)
skip() { if [ -n "${CI:-}" ]; then fail "$1" "$2 (a skip fails under CI)"; else echo "SKIP $1: $2"; fi; }

# expect CODE PATTERN NAME -- ARGS... : exit code, one-line message, no output
expect() {
  local code=$1 pattern=$2 name=$3
  shift 4
  rm -rf "$T/out"; mkdir -p "$T/out"
  ${VALGRIND:-} "$CT" build --quiet --size 32 "$@" 2>"$T/err" >/dev/null
  local rc=$?
  local lines
  lines=$(wc -l <"$T/err")
  if [ "$rc" -ne "$code" ]; then fail "$name" "exit $rc, wanted $code ($(head -c 300 "$T/err"))"; return; fi
  if ! grep -qE -- "$pattern" "$T/err"; then fail "$name" "message '$(cat "$T/err")' lacks /$pattern/"; return; fi
  if [ "$lines" -ne 1 ]; then fail "$name" "$lines lines of message: $(cat "$T/err")"; return; fi
  if [ -n "$(ls -A "$T/out")" ]; then fail "$name" "left files: $(ls -A "$T/out")"; return; fi
  pass "$name"
}

O="$T/out/t.npy"
expect 2 '--size.*4 \.\. 65536' "size 0" -- --size 0 -o "$O"
expect 2 '--size' "size negative" -- --size -3 -o "$O"
expect 2 '--size' "size not a number" -- --size abc -o "$O"
expect 2 '--tile.*> 0' "tile zero" -- --tile 0 -o "$O"
expect 2 '--tile.*> 0' "tile negative" -- --tile -1 -o "$O"
expect 2 '--tile.*not a finite' "tile NaN" -- --tile nan -o "$O"
expect 2 "Z1 must be deeper than Z0" "depths Z0:Z1:COUNT that rise are refused" -- --depths 2:1:10 -o "$O"
expect 2 "--rms-slope and --rms-height both normalize" "rms slope and rms height together are refused" -- --rms-slope 0.1 --rms-height 0.01 -o "$O"
mkdir -p "$T/dir.npy"
expect 2 "dir.npy: a directory, not a heightmap file" "a directory as height map says so" -- --heightmap "$T/dir.npy" -o "$O"
"$CT" build --quiet --size 32 --depths 0.5,1 -o "$T/f.vdb" -o "$T/f.npy" 2>/dev/null
"$CT" focus "$T/f.vdb" >/dev/null 2>"$T/err"
rc=$?; [ $rc -eq 2 ] && grep -q "read from a .npy table or slice" "$T/err" && pass "focus on a .vdb names what it reads" \
  || fail "focus on a .vdb names what it reads" "rc $rc: $(cat "$T/err")"
"$CT" build --quiet --size 128 --depths 1,3,6,10 -o "$T/fall.npy" 2>/dev/null
"$CT" focus "$T/fall.npy" 2>"$T/err" >/dev/null
grep -q "falls from the first" "$T/err" && pass "focus: S^2 falling from the first depth says the focus lies above it" \
  || fail "focus: S^2 falling from the first depth" "$(cat "$T/err")"
expect 2 '--depths.*malformed.*Z0:Z1:COUNT' "depths missing count" -- --depths 1:2 -o "$O"
expect 2 '--depths.*not a finite' "depths letters" -- --depths a,b -o "$O"
expect 2 '--depths.*malformed' "depths empty item" -- --depths 1,,2 -o "$O"
expect 2 '--depths.*>= 0' "depths negative" -- --depths -1 -o "$O"
expect 2 '--depths.*whole number' "depths count zero" -- --depths 0:1:0 -o "$O"
expect 2 '--depth.*not a finite' "depth inf" -- --depth inf -o "$O"
expect 2 '--surface.*ocean\|sine\|bump\|step' "unknown surface" -- --surface lake -o "$O"
expect 2 '--spectrum.*phillips\|jonswap' "unknown spectrum" -- --spectrum pm -o "$O"
expect 2 '--propagator.*asm\|fresnel' "unknown propagator" -- --propagator ray2 -o "$O"
expect 2 '--precision.*float\|double' "unknown precision" -- --precision half -o "$O"
expect 2 '--wavelength.*moravec, auto' "bad wavelength name" -- --wavelength blue -o "$O"
expect 2 '--wavelength.*moravec, auto' "negative wavelength" -- --wavelength -0.001 -o "$O"
expect 2 '--threads.*1 \.\. 1024' "threads zero" -- --threads 0 -o "$O"
expect 2 '--ior.*> 1' "ior below 1" -- --ior 0.9 -o "$O"
expect 2 '--rms-slope.*> 0' "rms slope zero" -- --rms-slope 0 -o "$O"
expect 2 '--frames.*--loop' "frames without loop" -- --frames 4 -o "$O"
expect 2 'sine period.*divide' "sine period not dividing the tile" -- --surface sine --sine-period 0.3 -o "$O"
expect 2 'unknown option' "unknown option" -- --colour red -o "$O"
expect 2 '--seed needs a value' "missing value" -- -o "$O" --seed
expect 2 'unknown output format.*\.npy' "unknown output format" -- -o "$T/out/t.txt"
expect 2 'no output' "no output" --
expect 2 'given twice' "same output twice" -- -o "$O" -o "$O"

# heightmap files
"$PY" - "$T" <<'PYEOF'
import sys, numpy as np
t = sys.argv[1]
np.save(t + "/rect.npy", np.zeros((32, 16)))
np.save(t + "/cube.npy", np.zeros((4, 4, 4)))
np.save(t + "/int.npy", np.zeros((32, 32), dtype=np.int32))
a = np.zeros((32, 32)); a[3, 7] = np.nan; np.save(t + "/nan.npy", a)
a = np.zeros((32, 32)); a[1, 2] = np.inf; np.save(t + "/inf.npy", a)
np.save(t + "/good.npy", 0.001 * np.cos(2 * np.pi * np.arange(32) / 8)[None, :].repeat(32, 0))
raw = open(t + "/good.npy", "rb").read()
open(t + "/trunc.npy", "wb").write(raw[: len(raw) - 100])
open(t + "/junk.npy", "wb").write(b"this is not numpy data at all" * 4)
open(t + "/junk.png", "wb").write(b"\x89PNG\r\n\x1a\n" + b"garbage" * 10)
PYEOF
expect 2 'rect.npy.*square.*32 x 16' "heightmap not square" -- --heightmap "$T/rect.npy" -o "$O"
expect 2 'cube.npy.*2D' "heightmap 3D" -- --heightmap "$T/cube.npy" -o "$O"
expect 2 'int.npy.*float32 or float64' "heightmap integer dtype" -- --heightmap "$T/int.npy" -o "$O"
expect 2 'nan.npy.*row 3, column 7.*finite' "heightmap NaN" -- --heightmap "$T/nan.npy" -o "$O"
expect 2 'inf.npy.*finite' "heightmap Inf" -- --heightmap "$T/inf.npy" -o "$O"
expect 2 'trunc.npy.*truncated' "heightmap truncated" -- --heightmap "$T/trunc.npy" -o "$O"
expect 2 'junk.npy.*not a .npy' "heightmap not npy" -- --heightmap "$T/junk.npy" -o "$O"
expect 2 'junk.png.*not a readable PNG' "heightmap corrupt PNG" -- --heightmap "$T/junk.png" --height-scale 0.01 -o "$O"
expect 2 'junk.png.*--height-scale' "PNG heightmap without scale" -- --heightmap "$T/junk.png" -o "$O"
expect 2 'missing.npy.*No such file' "heightmap missing" -- --heightmap "$T/missing.npy" -o "$O"
expect 2 '--size 64 contradicts' "size contradicts heightmap" -- --size 64 --heightmap "$T/good.npy" -o "$O"

# strict: a steep grating at a fixed long wavelength aliases
expect 2 '^caustab: --strict: the screen aliases' "strict refuses an aliased screen" -- --surface sine --sine-period 0.125 \
  --amplitude 0.05 --propagator asm --wavelength 0.0001 --strict -o "$O"
expect 2 '--wavelength is for the wave propagators.*beam' "a wavelength for beams is refused" -- --wavelength 0.001 -o "$O"
expect 2 'depth 1e\+300 m.*beams follow it up to' "a depth past the beams' reach is refused (any thread)" -- --depths 1,1e300 -o "$O"
expect 2 '--fresnel is for --propagator ray and beam' "--fresnel for waves is refused" -- --propagator asm --fresnel -o "$O"
expect 2 '--irradiance: 0: must be > 0' "--irradiance 0 is refused" -- --irradiance 0 -o "$O"
expect 2 '--preset: unknown .blue. \(accepted: stam96' "unknown preset" -- --preset blue -o "$O"
expect 2 '--rays is for --propagator ray and beam' "rays for waves are refused" -- --propagator asm --rays 2 -o "$O"

# the OpenVDB module is loaded only for .vdb files
CAUSTAB_VDB_MODULE=/nonexistent/libcaustab-vdb.so expect 2 't.vdb: cannot write .vdb: /nonexistent/libcaustab-vdb.so' \
  "a missing OpenVDB module: .vdb refused at the start, naming the module" -- -o "$T/out/t.vdb"
mkdir -p "$T/ld"
LD_DEBUG=libs "$CT" build --quiet --size 32 -o "$T/ld/t.npy" 2>"$T/ld/npy.log"
LD_DEBUG=libs "$CT" build --quiet --size 32 -o "$T/ld/t.vdb" 2>"$T/ld/vdb.log"
# (the AddressSanitizer tree links libstdc++ itself, for ASan's C++ interceptors)
cxx='|libstdc\+\+'
ldd "$CT" | grep -q 'libstdc++' && cxx=''
if ! grep -qE "libopenvdb|libtbb$cxx" "$T/ld/npy.log" && grep -q 'libopenvdb' "$T/ld/vdb.log" && [ -s "$T/ld/t.vdb" ]; then
  pass "a .npy build loads no OpenVDB, TBB or (but where the program links it) C++ runtime; a .vdb build loads the module"
else fail "lazy OpenVDB" "npy run loaded: $(grep -oE 'lib(openvdb|tbb|stdc\+\+)[^ ]*' "$T/ld/npy.log" | sort -u | tr '\n' ' ')"; fi

# I/O failures: exit 1 with the path and the reason
expect 1 'nodir/t.npy.*No such file or directory' "output directory missing" -- -o "$T/out/nodir/t.npy"
touch "$T/afile"
expect 1 'afile/t.npy.*Not a directory' "output under a file" -- -o "$T/afile/t.npy"
# a full disk: a 64 KiB tmpfs (needs root); the 96^2 x 10 table is 360 KiB,
# more than fits in every format (OpenVDB's own writer once "succeeded" here
# with a truncated file)
mkdir -p "$T/small"
if mount -t tmpfs -o size=64k tmpfs "$T/small" 2>/dev/null; then
  for ext in npy exr vdb df3 png; do
    "$CT" build --quiet --size 96 --depths 0:1:10 -o "$T/small/t.$ext" 2>"$T/err"
    rc=$?
    if [ $rc -eq 1 ] && grep -q "small/t\..*No space left" "$T/err" && [ -z "$(ls -A "$T/small")" ]; then
      pass "full disk, .$ext: exits 1, names the path and the reason, leaves nothing"
    else fail "full disk, .$ext" "rc $rc: $(cat "$T/err"); left: $(ls -A "$T/small")"; fi
    rm -f "$T/small"/*
  done
  umount "$T/small"
fi
# ... and mid-animation: the frames completed before are kept, listed and intact
if mount -t tmpfs -o size=256k tmpfs "$T/small" 2>/dev/null; then
  "$CT" build --quiet --size 32 --depths 0:1:10 --loop 1 --frames 20 -o "$T/small/a.exr" 2>"$T/err"
  rc=$?
  check=$("$PY" - "$T/small" <<'PYEOF'
import os, sys, zlib
d = sys.argv[1]
lines = open(os.path.join(d, "a.exr.frames")).read().split("\n")
listed, frames = set(), 0
for ln in lines[1:]:
    if ln.startswith("file "):
        _, size, crc, name = ln.split(" ", 3)
        data = open(os.path.join(d, name), "rb").read()
        assert len(data) == int(size) and zlib.crc32(data) == int(crc, 16), name
        listed.add(name)
    elif ln.startswith("end frame"):
        frames += 1
others = set(os.listdir(d)) - listed - {"a.exr.frames"}
print("ok %d" % frames if frames >= 1 and not others else "bad %d %s" % (frames, sorted(others)))
PYEOF
)
  if [ $rc -eq 1 ] && grep -q 'No space left' "$T/err" && grep -q 'kept.*add --resume to continue' "$T/err" && [ "${check%% *}" = ok ]; then
    pass "full disk mid-animation: exit 1; ${check#ok } complete frames kept, listed, intact, the message says --resume continues; nothing else"
  else fail "full disk mid-animation" "rc $rc: $(cat "$T/err"); $check"; fi
  umount "$T/small"
else
  skip "full disk mid-build and mid-animation" "needs root (mounts a small tmpfs)"
fi

# threads: bitwise identical tables
"$CT" build --quiet --size 96 --depths 0:1.5:9 --threads 1 -o "$T/t1.npy" &&
"$CT" build --quiet --size 96 --depths 0:1.5:9 --threads 2 -o "$T/t2.npy" &&
"$CT" build --quiet --size 96 --depths 0:1.5:9 --threads 5 -o "$T/t5.npy"
if cmp -s "$T/t1.npy" "$T/t2.npy" && cmp -s "$T/t1.npy" "$T/t5.npy"; then pass "bitwise identical for 1, 2, 5 threads"
else fail "bitwise identical for 1, 2, 5 threads" "tables differ"; fi
"$CT" build --quiet --size 64 --depths 0:1:4 --loop 2 --frames 3 --threads 1 --precision double -o "$T/f1.npy" &&
"$CT" build --quiet --size 64 --depths 0:1:4 --loop 2 --frames 3 --threads 2 --precision double -o "$T/f2.npy"
if cmp -s "$T/f1.npy" "$T/f2.npy"; then pass "bitwise identical animation for 1, 2 threads (double)"
else fail "bitwise identical animation for 1, 2 threads (double)" "tables differ"; fi

# nothing silently ignored: options that cannot shape the chosen surface, out-of-range values,
# options of another command
expect 2 '--rms-slope has no effect on --surface sine' "--rms-slope on a sine is refused" -- --surface sine --rms-slope 0.1 -o "$O"
expect 2 '--wind has no effect on --surface bump' "--wind on a bump is refused" -- --surface bump --wind 3 -o "$O"
expect 2 '--amplitude has no effect on --surface ocean' "--amplitude on the ocean is refused" -- --amplitude 0.01 -o "$O"
expect 2 '--loop has no effect on --surface step' "--loop on a step (a still surface) is refused" -- --surface step --loop 2 --frames 4 -o "$O"
expect 2 '--png-percentile.*accepted.*100' "--png-percentile 150 is refused" -- --png-percentile 150 -o "$T/out/t.png"
expect 2 '--direction.*accepted -360 .. 360' "--direction 1e308 is refused" -- --direction 1e308 -o "$O"
expect 2 'build does not take --json.*caustab plan' "build refuses plan's --json" -- --json -o "$O"
expect 2 'build does not take --y.*caustab slice' "build refuses slice's --y" -- --y 0.5 -o "$O"
for cmd in build slice plan; do
  "$CT" $cmd --help >"$T/help_$cmd"
done
if grep -q -- '--json' "$T/help_build" || grep -q -- '--y ' "$T/help_build" || grep -q -- '--frames' "$T/help_slice" ||
   ! grep -q -- '--ranks' "$T/help_plan" || ! grep -q -- '--x ' "$T/help_slice"; then
  fail "each command's --help lists its own options" "build/slice/plan help lists another command's flags"
else pass "each command's --help lists its own options"; fi

# help documents every flag it parses
"$CT" build --help >"$T/help"
missing=""
for f in --size --tile --depths --depth --surface --heightmap --height-scale --amplitude --sine-period \
         --sine-dims --radius --wind --direction --rms-height --rms-slope --spectrum --seed --time --loop \
         --frames --ior --wavelength --propagator --precision --threads --quiet --strict; do
  grep -q -- "$f" "$T/help" || missing="$missing $f"
done
[ -z "$missing" ] && pass "--help lists every flag" || fail "--help lists every flag" "missing$missing"
"$CT" --version | grep -qE '^caustab [0-9]+\.[0-9]+' && pass "--version" || fail "--version" "no version"

# warnings: Fresnel outside its validity, loop modes frozen (and refused under --strict)
"$CT" build --size 64 --surface step --amplitude 0.01 --propagator fresnel --depth 5 -o "$T/fr.npy" 2>"$T/err"
grep -q 'warning: Fresnel is outside its validity.*--propagator asm' "$T/err" && pass "warns when Fresnel is invalid" \
  || fail "warns when Fresnel is invalid" "$(cat "$T/err")"
"$CT" build --size 64 --depth 0.5 --loop 0.05 --frames 2 -o "$T/fz.npy" 2>"$T/err"
grep -q 'warning: a loop of 0.05 s freezes [0-9]* modes.*(--loop)' "$T/err" && pass "warns of frozen loop modes" \
  || fail "warns of frozen loop modes" "$(cat "$T/err")"
expect 2 '^caustab: --strict: a loop of 0.05 s freezes' "strict refuses frozen loop modes, naming --strict" -- --depth 0.5 --loop 0.05 --frames 2 --strict -o "$O"

# progress: a line on a terminal, none when stderr is a file
if command -v script >/dev/null; then
  script -qec "$CT build --size 64 --depths 0:1:30 -o $T/pr.npy" /dev/null >"$T/tty" 2>&1
  grep -q 'slice 30/30 (100%)' "$T/tty" && pass "progress line on a terminal" || fail "progress line on a terminal" "$(tail -c 300 "$T/tty")"
else
  skip "progress line on a terminal" "needs script (apt-get install bsdutils)"
fi
"$CT" build --size 64 --depths 0:1:30 -o "$T/pr.npy" 2>"$T/err"
grep -q 'slice [0-9]*/30' "$T/err" && fail "no progress line into a file" "$(cat "$T/err")" || pass "no progress line into a file"

# the ray propagator and the sun's disk
expect 2 '--rays.*1 \.\. 16' "rays zero" -- --propagator ray --rays 0 -o "$O"
expect 2 '--sun: 50: accepted 0 .* to 10 degrees' "sun too large" -- --sun 50 -o "$O"
expect 2 '--sun: -1: accepted 0' "sun negative" -- --sun -1 -o "$O"
expect 2 '--sun-radius: 95: accepted 0' "sun radius absurd" -- --sun-radius 95 -o "$O"
expect 2 '--sun-elevation: 0: accepted above 0 .* up to 90' "sun on the horizon" -- --sun-elevation 0 -o "$O"
expect 2 '--sun-elevation: 95: accepted' "sun past the zenith" -- --sun-elevation 95 -o "$O"
expect 2 '--sun-elevation.*not a finite' "sun elevation NaN" -- --sun-elevation nan -o "$O"
expect 2 '--sun-azimuth.*not a finite' "sun azimuth NaN" -- --sun-azimuth nan -o "$O"
expect 2 'sun elevation 5 degrees with radius 6: part of the disk is below the horizon' "sun disk below the horizon" -- --sun-elevation 5 --sun-radius 6 -o "$O"
expect 2 'sun elevation 3 degrees.*these waves shadow each other.*asm propagator.*beam or ray propagator models them.*raise the sun above' "a sun low enough for shadows is refused for the waves, naming what models them" -- --propagator asm --sun-elevation 3 -o "$O"
expect 2 '--fresnel and --no-fresnel: give one' "--fresnel with --no-fresnel is refused" -- --fresnel --no-fresnel -o "$O"
# --preset sea weighs by Fresnel (rays, beams): off with --no-fresnel, left out for a wave propagator
"$CT" build --quiet --size 32 --preset sea --depths 0.5 -o "$T/ps.npy" && "$CT" build --quiet --size 32 --preset sea --no-fresnel --depths 0.5 -o "$T/pn.npy" &&
  "$CT" build --quiet --size 32 --preset sea --propagator asm --depths 0.5 -o "$T/pa.npy" &&
  grep -q '"fresnel": true' "$T/ps.json" && grep -q '"fresnel": false' "$T/pn.json" && grep -q '"fresnel": false' "$T/pa.json" &&
  pass "--preset sea: Fresnel on for beams, off with --no-fresnel, left out for asm" ||
  fail "--preset sea: Fresnel on for beams, off with --no-fresnel, left out for asm" "$(grep -o '"fresnel": [a-z]*' "$T"/p?.json)"
# beams and rays model the shadows: one note (not a warning: --strict builds), the share in the sidecar
for p in beam ray; do
  rm -f "$T/low.npy" "$T/low.json"
  if "$CT" build --size 32 --strict --propagator $p --sun-elevation 3 --depths 0.5 -o "$T/low.npy" >"$T/low.out" 2>"$T/low.err" &&
     [ "$(grep -c 'below .* degrees, where these waves begin to shadow each other: up to .*% of the surface is in shadow' "$T/low.err")" = 1 ] &&
     ! grep -q warning "$T/low.err" &&
     /usr/bin/python3 -c "import json,sys; s=json.load(open('$T/low.json'))['shadows']; sys.exit(not (s['onset_elevation_deg'] > 3 and 0 < s['share'][0] < 1))"; then
    pass "$p under a sun at 3 degrees builds under --strict, one note, the shadowed share in the sidecar"
  else fail "$p under a sun at 3 degrees builds under --strict, one note, the shadowed share in the sidecar" "$(head -c 400 "$T/low.err")"; fi
done
# the beam's refinement (issue 30): its flags, the plan's accuracy line, --strict past the tolerance
expect 2 '--disk-resolve is for a uniform beam \(--rays S\).*--beam-tolerance' "--disk-resolve without --rays is refused" -- --disk-resolve 2 -o "$O"
expect 2 '--beam-tolerance bounds the default refinement: --rays 2 fixes' "--beam-tolerance with --rays is refused" -- --rays 2 --beam-tolerance 0.02 -o "$O"
expect 2 '--beam-tolerance.*must be > 0' "--beam-tolerance 0 is refused" -- --beam-tolerance 0 -o "$O"
expect 2 '--beam-tolerance is for --propagator beam' "--beam-tolerance for a ray table is refused" -- --propagator ray --beam-tolerance 0.02 -o "$O"
expect 2 '--disk-resolve.*1 \.\. 5' "--disk-resolve past 5 is refused" -- --rays 1 --disk-resolve 6 -o "$O"
expect 2 'strict.*finest refinement tried.*past --beam-tolerance 0.0001.*--rays 4' "--strict refuses a refinement past what is tried, nothing written" -- --strict --beam-tolerance 0.0001 --depths 0.3,0.8 -o "$O"
if "$CT" plan --size 64 --depths 0.2,0.6 -o "$T/acc.npy" 2>/dev/null | grep -qE '^accuracy    beam [123] x [123] cells a pixel.*chosen for --beam-tolerance 0.03\): estimated error [0-9.]+ at 0.2 m, [0-9.]+ at 0.6 m$' &&
   "$CT" plan --size 64 --rays 1 --depths 0.2,0.6 -o "$T/acc.npy" 2>/dev/null | grep -qE '^accuracy    beam 1 x 1 cells a pixel \(given\)'; then
  pass "plan prints the beam's refinement and its estimated error at each depth (chosen, or given)"
else fail "plan prints the beam's refinement and its estimated error at each depth (chosen, or given)" "$("$CT" plan --size 64 --depths 0.2,0.6 -o "$T/acc.npy" 2>&1 | grep accuracy)"; fi
# the sea state from the wind
expect 2 '--inverse-wave-age.*0.84' "an inverse wave age past 5 is refused" -- --spectrum elfouhaily --inverse-wave-age 6 -o "$O"
expect 2 '--fetch is for --spectrum elfouhaily' "--fetch with another spectrum is refused" -- --fetch 1000 -o "$O"
expect 2 '--inverse-wave-age and --fetch both set the wave age' "both wave ages are refused" -- --spectrum elfouhaily --inverse-wave-age 1 --fetch 1000 -o "$O"
expect 2 'fetch 10 m under a 10 m/s wind is a sea younger' "a fetch too short for the spectrum is refused" -- --spectrum elfouhaily --wind 10 --fetch 10 -o "$O"
for u in 3 10; do "$CT" build --quiet --size 64 --tile 1 --depths 0.5 --spectrum elfouhaily --wind $u -o "$T/elf$u.npy"; done
/usr/bin/python3 -c "
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
assert a['surface']['rms_slope'] == 0 and a['surface']['cutoff'] == 0, a['surface']
assert 0 < a['built']['rms_slope'] < b['built']['rms_slope'], (a['built'], b['built'])
assert a['built']['slope_variance_total'] >= a['built']['slope_variance'] * 0.9" "$T/elf3.json" "$T/elf10.json" &&
  pass "--spectrum elfouhaily: no rms and no cutoff unless given, the sea steeper under a stronger wind (the sidecar's built rms)" ||
  fail "--spectrum elfouhaily sea states" "$(cat "$T/elf3.json")"
"$CT" plan --spectrum elfouhaily --wind 10 --size 128 --tile 4 > "$T/plan_unres" 2>&1
grep -q 'warning     unresolved: the grid holds 4[0-9]% of the sea.s slope variance' "$T/plan_unres" &&
  pass "plan warns when the grid misses over a third of the sea's slope variance" || fail "plan's unresolved warning" "$(cat "$T/plan_unres")"
"$CT" plan --wind 5 --sun-elevation 60 --depths 0:10:21 > "$T/plan_tile" 2>&1
"$CT" plan --wind 5 --sun-elevation 60 --depths 0:4:9 > "$T/plan_tile4" 2>&1
grep -q "warning     tile: the tile's own waves (wavelengths 1 .. 0.5 m) focus from about [0-9.]* m down" "$T/plan_tile" &&
  ! grep -q "warning     tile" "$T/plan_tile4" &&
  pass "plan warns when the tile's own waves focus above the deepest depth (10 m on a 1 m tile), not above it (4 m)" ||
  fail "plan's tile warning" "$(cat "$T/plan_tile" "$T/plan_tile4")"
"$CT" plan --tile 20 --wind 5 --loop 2 --frames 4 --depths 1 > "$T/plan_loop" 2>&1
loop=$(sed -n 's/.*a loop of \([0-9.]*\) s or longer freezes nothing visible.*/\1/p' "$T/plan_loop")
[ -n "$loop" ] && "$CT" plan --tile 20 --wind 5 --loop "$loop" --frames 4 --depths 1 > "$T/plan_loop2" 2>&1 &&
  ! grep -q "warning     frozen" "$T/plan_loop2" &&
  pass "the frozen-loop warning names the shortest loop that freezes nothing ($loop s), and that loop is unwarned" ||
  fail "the frozen-loop warning's shortest loop" "$(cat "$T/plan_loop" "$T/plan_loop2" 2>/dev/null)"
"$CT" slice --quiet --size 32 --depths 0,1 --y 0.3 --irradiance 1000 -o "$T/sl_irr.npy" 2>"$T/err"; rc=$?
[ $rc -eq 2 ] && grep -q 'caustab slice does not take --irradiance' "$T/err" && [ ! -e "$T/sl_irr.npy" ] &&
  pass "caustab slice refuses --irradiance (its lines are relative), nothing written" || fail "slice --irradiance refused" "rc $rc: $(cat "$T/err")"
# the water
expect 2 "--water: unknown 'lake' \(accepted: none clear coastal turbid\)" "an unknown water names the waters" -- --water lake -o "$O"
expect 2 '--water-scattering.*>= 0' "negative water scattering" -- --water-scattering -0.1 -o "$O"
expect 2 '--water-absorption.*>= 0' "negative water absorption" -- --water clear --water-absorption -1 -o "$O"
expect 2 '--backscatter-fraction: 0.6: accepted \(0, 0.5\)' "a backscatter fraction past 0.5" -- --backscatter-fraction 0.6 -o "$O"
expect 2 '--backscatter-fraction: 0: accepted \(0, 0.5\)' "a backscatter fraction of 0" -- --backscatter-fraction 0 -o "$O"
expect 2 '--sky: foggy: accepted none, clear, hazy, overcast or a fraction 0 .. 1' "an unknown sky names the skies" -- --sky foggy -o "$O"
expect 2 '--sky: 1.5: accepted none, clear, hazy, overcast or a fraction 0 .. 1' "a sky fraction past 1" -- --sky 1.5 -o "$O"
"$CT" build --quiet --size 32 --depths 0.5,1 --sky clear -o "$T/sk.npy" && /usr/bin/python3 -c "
import json, sys
d = json.load(open(sys.argv[1]))
assert d['sky'] == 'clear' and 'water' not in d, d" "$T/sk.json" &&
  pass "--sky without --water: a clear sky over water that does not scatter" || fail "--sky without --water" "$(cat "$T/sk.json")"
"$CT" build --quiet --size 32 --depths 0.5,1 --water coastal -o "$T/wsk.npy" && /usr/bin/python3 -c "
import json, sys
assert json.load(open(sys.argv[1]))['sky'] == 'clear'" "$T/wsk.json" &&
  pass "with --water and no --sky the sky is clear" || fail "with --water the sky is clear" "$(cat "$T/wsk.json")"
"$CT" build --quiet --size 32 --depths 0.5,1 --water-scattering 0.5 -o "$T/wo.npy" &&
  /usr/bin/python3 -c "
import json, sys
w = json.load(open(sys.argv[1]))['water']
assert w == {'scattering': 0.5, 'absorption': 0.1225, 'backscatter': 0.0183}, w" "$T/wo.json" &&
  pass "an override without --water starts from coastal (its absorption and B kept in the sidecar)" ||
  fail "an override without --water starts from coastal" "$(cat "$T/wo.json")"
"$CT" build --quiet --size 32 --depths 0.5,1 --water-scattering 0.5 --water clear -o "$T/wc.npy" &&
  /usr/bin/python3 -c "
import json, sys
w = json.load(open(sys.argv[1]))['water']
assert w['scattering'] == 0.5 and w['absorption'] == 0.114 - 0.0565, w" "$T/wc.json" &&
  pass "--water NAME is the base wherever it stands; the override wins" || fail "--water NAME is the base" "$(cat "$T/wc.json")"
expect 2 '--stats .*s.txt: accepted a .json path' "--stats takes a .json path" -- --stats "$T/out/s.txt"
expect 2 'would both write NAME.json' "a .npy's sidecar and statistics of the same name" -- -o "$T/out/x.npy" --stats "$T/out/x.json"
expect 2 '--aperture shapes .json outputs' "--aperture without statistics to shape" -- --aperture 0.05 -o "$O"
expect 2 'aperture 0.001 m is smaller than a pixel' "a statistics aperture below a pixel" -- --aperture 0.001 --stats "$T/out/s.json"
expect 2 '--chlorophyll: 30: accepted 0.02 .. 25 mg/m\^3' "a chlorophyll past Case 1's fit" -- --chlorophyll 30 -o "$O"
expect 2 '--water and --chlorophyll: give one' "--water and --chlorophyll together" -- --chlorophyll 1 --water clear -o "$O"
"$CT" build --quiet --size 32 --depths 0.5,1 --chlorophyll 1 --water-absorption 0.01 -o "$T/chl.npy" &&
  /usr/bin/python3 -c "
import json, sys
w = json.load(open(sys.argv[1]))['water']
assert w == {'scattering': 0.3, 'absorption': 0.01, 'chlorophyll': 1, 'backscatter': 0.012}, w" "$T/chl.json" &&
  pass "--chlorophyll 1: Case 1 water (b 0.3, B 0.012), the override on top, both in the sidecar" ||
  fail "--chlorophyll in the sidecar" "$(cat "$T/chl.json")"
"$CT" build --quiet --size 32 --depths 0.5,1 --water none -o "$T/wn.npy" && "$CT" build --quiet --size 32 --depths 0.5,1 -o "$T/wd.npy" &&
  cmp -s "$T/wn.npy" "$T/wd.npy" && cmp -s "$T/wn.json" "$T/wd.json" &&
  pass "--water none is bit for bit the table without it (and its sidecar)" || fail "--water none is bit for bit" "differ"
"$CT" build --quiet --size 64 --depths 0:1:3 --propagator ray --rays 2 --sun 0.2665 -o "$T/ray.npy" &&
  [ -s "$T/ray.npy" ] && pass "ray propagator with the sun's disk builds" || fail "ray propagator with the sun's disk builds" "no table"

# interruption: SIGINT / SIGTERM mid-build leave nothing behind, exit 130 / 143
for sig in INT TERM; do
  rm -rf "$T/sig"; mkdir -p "$T/sig"
  "$CT" build --quiet --size 256 --depths 0:2:3000 -o "$T/sig/a.npy" -o "$T/sig/a.exr" -o "$T/sig/a.vdb" 2>"$T/err" &
  pid=$!
  sleep 0.7
  kill -"$sig" "$pid"
  wait "$pid"
  rc=$?
  want=$([ $sig = INT ] && echo 130 || echo 143)
  if [ "$rc" -eq "$want" ] && [ -z "$(ls -A "$T/sig")" ] && grep -q "interrupted" "$T/err"; then pass "SIG$sig: exit $want, nothing left"
  else fail "SIG$sig: exit $want, nothing left" "rc $rc, left: $(ls -A "$T/sig"), $(cat "$T/err")"; fi
done

# a slice stops at SIGINT too, whichever way it makes its lines: beams (their rows alone, one section a
# thread) and rays (full slices from the depth stack), and while the default beam's refinement is chosen
# (its probes poll the same hook); the calling thread polls, nothing is written.
# slice_sigint NAME DELAY MESSAGE ARGS...: SIGINT after DELAY s, exit 130, nothing left, MESSAGE said
slice_sigint() {
  local name=$1 delay=$2 message=$3
  shift 3
  rm -rf "$T/sig"; mkdir -p "$T/sig"
  "$CT" slice --quiet "$@" -o "$T/sig/s.npy" -o "$T/sig/s.png" 2>"$T/err" &
  local pid=$!
  sleep "$delay"
  kill -INT "$pid"
  wait "$pid"
  local rc=$?
  if [ "$rc" -eq 130 ] && [ -z "$(ls -A "$T/sig")" ] && grep -q "$message" "$T/err"; then
    pass "$name at SIGINT: exit 130, nothing left"
  else fail "$name at SIGINT: exit 130, nothing left" "rc $rc, left: $(ls -A "$T/sig"), $(cat "$T/err")"; fi
}
slice_sigint "slice --y 0.3" 0.7 "interrupted after [0-9]* of [0-9]* depths" --y 0.3 --size 512 --rays 1 --depths 0:2:20000
slice_sigint "slice --x 0.3 --propagator ray" 0.7 "interrupted after [0-9]* of [0-9]* depths" --x 0.3 --propagator ray --size 256 --depths 0:2:3000
slice_sigint "a slice while the refinement is chosen" 0.1 "interrupted while the refinement was chosen; nothing written" --y 0.3 --size 1024 --depths 0:2:2000

# limits: absurd sizes and counts are refused, naming the limit, at once
expect 2 '--size.*4 \.\. 65536' "size past the limit" -- --size 65537 -o "$O"
expect 2 '--depths.*1 \.\. 1000000' "depth count past the limit" -- --depths 0:1:1000001 -o "$O"
expect 2 '--frames.*1 \.\. 100000' "frame count past the limit" -- --loop 1 --frames 100001 -o "$O"
expect 2 '--max-memory: this build needs about .* GiB.*raise max_memory' "a terabyte table is refused by the memory budget" -- --size 65536 \
  --depths 0:1:1000000 -o "$T/out/t.vdb"
expect 2 '--max-memory.*accepted: bytes' "max-memory garbage" -- --max-memory 12Q -o "$O"

# glibc's malloc on huge pages: build and slice start themselves once more
# with GLIBC_TUNABLES=glibc.malloc.hugetlb=1, not when the user set it, and
# the table is the same bits either way
if command -v strace >/dev/null; then
  execs() { strace -f -qq -e trace=execve "$@" 2>&1 >/dev/null | grep -c 'execve("/proc/self/exe"'; }
  args=(build --quiet --size 64 --depths 0.1:1:4)
  once=$(execs "$CT" "${args[@]}" -o "$T/h1.npy")
  kept=$(execs env GLIBC_TUNABLES= "$CT" "${args[@]}" -o "$T/h2.npy")
  info=$(execs "$CT" info "$T/h1.npy")
  if [ "$once" = 1 ] && [ "$kept" = 0 ] && [ "$info" = 0 ] && cmp -s "$T/h1.npy" "$T/h2.npy"; then
    pass "build re-executes itself once on huge pages (not with GLIBC_TUNABLES set, not for info); same table"
  else
    fail "huge-page re-exec" "execs: $once default, $kept with GLIBC_TUNABLES set, $info for info; tables differ: $(cmp "$T/h1.npy" "$T/h2.npy")"
  fi
  # --threads 1 keeps OpenVDB's own parallel work (copying slices in,
  # compressing and freeing leaves) on the calling thread: a .vdb build
  # starts no thread beyond the .npy build's and those of loading the module
  # (as many as reading a .vdb with caustab info starts); before the arena a
  # TBB worker started at the grid's release
  made() { strace -f -e trace=clone,clone3 -o "$T/clones" "$@" >/dev/null 2>&1; echo $(( $(grep -c 'exited with' "$T/clones") - 1 )); }
  args=(build --quiet --threads 1 --size 128 --depths 0:1:17)
  npy=$(made "$CT" "${args[@]}" -o "$T/t1.npy")
  vdb=$(made "$CT" "${args[@]}" -o "$T/t1.vdb")
  load=$(made "$CT" info "$T/t1.vdb")
  if [ "$vdb" -le $((npy + load)) ]; then pass "--threads 1: OpenVDB's work starts no thread of its own ($vdb = .npy's $npy + the module's $load)"
  else fail "--threads 1: OpenVDB's work starts no thread of its own" "$vdb threads, the .npy build $npy, loading the module $load"; fi
else
  skip "huge-page re-exec and the writers' threads" "needs strace (apt-get install strace)"
fi

# the options reference and the man page are the option tables' (scripts/docs.sh)
root=$(cd "$(dirname "$0")/.." && pwd)
CAUSTAB=$CT bash "$root/scripts/docs.sh" --check 2>"$T/err" && pass "docs/OPTIONS.md and the man page's options are what the option tables say" \
  || fail "docs/OPTIONS.md and the man page's options are the tables'" "$(cat "$T/err")"
if command -v man >/dev/null; then
  man -l "$root/docs/caustab.1" 2>/dev/null | sed 's/‐//g' | tr -s ' \n' ' ' > "$T/man.txt"
  missing=""
  for cmd in build slice plan tonemap; do
    for o in $("$CT" $cmd --help 2>&1 | grep -oE '^ +(-o|--[a-z0-9-]+)' | tr -d ' '); do
      grep -qF -- " $o " "$T/man.txt" || missing="$missing $cmd:$o"
    done
  done
  [ -z "$missing" ] && pass "the man page covers every option of build, slice, plan and tonemap --help" \
    || fail "the man page covers every option" "missing:$missing"
else
  skip "the man page covers every option" "needs man (apt-get install man-db)"
fi

# the library's stages include only from those below them (scripts/check_layers.sh)
bash "$root/scripts/check_layers.sh" > "$T/layers" 2>&1 && pass "the library's stages include only downward ($(tail -1 "$T/layers"))" \
  || fail "the library's stages include only downward" "$(head -3 "$T/layers")"
