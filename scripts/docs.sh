#!/usr/bin/env bash
# The options reference from the option tables (src/cli/cli_options.c and
# the tables of tonemap and focus): docs/OPTIONS.md, and the options of the
# man page docs/caustab.1 between its BEGIN OPTIONS and END OPTIONS lines.
# --check: write nothing, exit 1 if either file is not what the tables say
# (tests/cli.sh runs that, so neither can drift from the program).
set -euo pipefail
cd "$(dirname "$0")/.."
CT=${CAUSTAB:-build/caustab}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$CT" --options-reference md > "$tmp/OPTIONS.md"
"$CT" --options-reference man > "$tmp/options.roff"
awk -v gen="$tmp/options.roff" '
  /^\.\\" END OPTIONS/ { skip = 0 }
  !skip { print }
  /^\.\\" BEGIN OPTIONS/ { while ((getline line < gen) > 0) print line; skip = 1 }
' docs/caustab.1 > "$tmp/caustab.1"
if [ "${1:-}" = --check ]; then
  cmp -s "$tmp/OPTIONS.md" docs/OPTIONS.md || { echo "docs/OPTIONS.md is not the option tables' (bash scripts/docs.sh)" >&2; exit 1; }
  cmp -s "$tmp/caustab.1" docs/caustab.1 || { echo "docs/caustab.1's options are not the option tables' (bash scripts/docs.sh)" >&2; exit 1; }
  exit 0
fi
cp "$tmp/OPTIONS.md" docs/OPTIONS.md
cp "$tmp/caustab.1" docs/caustab.1
echo "docs.sh: wrote docs/OPTIONS.md and docs/caustab.1's options"
