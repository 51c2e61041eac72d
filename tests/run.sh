#!/usr/bin/env bash
# Runs every test of caustab and ends with the line "N passed, N failed,
# N skipped". Each test prints "PASS name" / "FAIL name: detail" lines, and
# "SKIP name: needs TOOL (apt-get install PACKAGE)" for checks whose reader
# is missing (with CI set, as .ci/run runs, those are FAIL lines instead:
# tests/pycheck.py); a test program that exits nonzero without a FAIL line
# counts as one failure.
set -u
cd "$(dirname "$0")/.."
B=${B:-build}   # the build tree under test (make asan / ubsan use their own)
export CAUSTAB="$PWD/$B/caustab"
export CAUSTAB_WISDOM="$PWD/$B/test-wisdom"
c_only=0
[ "${1:-}" = --c-only ] && c_only=1   # the C tests and the CLI contract only
PY=/usr/bin/python3
passed=0
failed=0
skipped=0

run() {
  local out rc p f s label="$*"
  [ ${#label} -gt 120 ] && label="${label:0:100} ... ($# arguments)"
  echo "== $label"
  out=$("$@" 2>&1)
  rc=$?
  printf '%s\n' "$out" | grep -E '^(FAIL|SKIP|#)' || true
  p=$(printf '%s\n' "$out" | grep -c '^PASS')
  f=$(printf '%s\n' "$out" | grep -c '^FAIL')
  s=$(printf '%s\n' "$out" | grep -c '^SKIP')
  if [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then
    printf '%s\n' "$out" | tail -5
    echo "FAIL $label: exit status $rc"
    f=1
  fi
  echo "   $p passed, $f failed, $s skipped"
  passed=$((passed + p))
  failed=$((failed + f))
  skipped=$((skipped + s))
}

for t in "$B"/tests/test_*; do run ${VALGRIND:-} "$t"; done
for t in npy png exr options; do run ${VALGRIND:-} "$B/tests/fuzz_$t" tests/fuzz/corpus/$t/*; done
run bash tests/cli.sh
if [ "$c_only" = 1 ]; then
  echo "$passed passed, $failed failed, $skipped skipped"
  [ "$failed" -eq 0 ]
  exit
fi
run "$PY" tests/test_reference.py
run "$PY" tests/test_exports.py
run "$PY" tests/test_scenes.py
run "$PY" tests/test_slice.py
run "$PY" tests/test_plan.py
run "$PY" tests/test_resume.py
run "$PY" tests/test_sunlight.py
run "$PY" tests/test_colour.py
run "$PY" tests/test_sea.py
run "$PY" tests/test_low_sun.py
run "$PY" tests/test_fidelity.py
run "$PY" tests/test_tonemap.py
run "$PY" tests/test_blender.py
run "$PY" tests/test_mpi.py
run bash tests/test_install.sh

echo "$passed passed, $failed failed, $skipped skipped"
[ "$failed" -eq 0 ]
