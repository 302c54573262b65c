#!/usr/bin/env bash
# Summarises the tests a `cargo test` run left out: reads its output (a file, or stdin) and prints
# one line per reason, from libtest's "test NAME ... ignored, needs ..." lines. The tests that
# need a tool or data this machine may lack are marked #[ignore = "needs ..."], so they count as
# ignored, never as passed; `.ci/run` runs them where what they need is installed.
#
#   cargo test --release --workspace 2>&1 | tee test.log; scripts/ignored-tests.sh test.log
set -euo pipefail
log="${1:-/dev/stdin}"
lines="$(sed -n 's/^test \(.*\) \.\.\. ignored, \(.*\)$/\2/p' "$log" | sort | uniq -c | sort -rn)"
if [ -z "$lines" ]; then
  echo "ignored tests: none"
  exit 0
fi
total="$(printf '%s\n' "$lines" | awk '{n += $1} END {print n}')"
echo "ignored tests: $total (not run, not counted as passed; run them with -- --include-ignored):"
printf '%s\n' "$lines" | sed 's/^ */  /'
