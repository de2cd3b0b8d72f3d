#!/usr/bin/env bash
# Runs the format check on bad_format/ (one badly and one well formatted
# file) and passes only if it fails, names the bad file and not the good
# one: the check can fail.
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
out="$("$here/check_format.sh" tests/house_rules/bad_format/badly_formatted.cc \
  tests/house_rules/bad_format/well_formatted.cc)"
rc=$?
echo "$out"
[ "$rc" -eq 1 ] || { echo "expected exit 1, got $rc"; exit 1; }
for e in "tests/house_rules/bad_format/badly_formatted.cc: not formatted as .clang-format says" \
         "format check: 1 of 2 file(s) not formatted"; do
  grep -qF -- "$e" <<<"$out" || { echo "missing: $e"; exit 1; }
done
if grep -qF "well_formatted.cc:" <<<"$out"; then echo "false positive on well_formatted.cc"; exit 1; fi
echo "format check: the planted badly formatted file is reported"
