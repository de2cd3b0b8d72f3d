#!/usr/bin/env bash
# Runs the house-rules check on bad_tree/ (one violation of each kind) and
# passes only if it fails and names each violation: the check can fail.
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
out="$("$here/check_house_rules.sh" "$here/bad_tree")"
rc=$?
echo "$out"
expected=(
  "radiopt/scene/uses_later_stage.h:3: stage 'scene' includes 'radiopt/output/image.h' from the later stage 'output'"
  "radiopt/output/cites_outside.h:1: cites DESIGN.md"
  "radiopt/output/cites_outside.h:1: cites a tracker issue number"
  "radiopt/output/cites_outside.h:3: library code includes 'tools/flag_syntax.h'"
  "radiopt/nostage/file.h:1: stage folder 'nostage' is not in the pipeline order"
  "house rules: 5 violation(s)"
)
[ "$rc" -eq 1 ] || { echo "expected exit 1, got $rc"; exit 1; }
for e in "${expected[@]}"; do
  grep -qF -- "$e" <<<"$out" || { echo "missing: $e"; exit 1; }
done
# The clean include of an earlier stage is not reported.
if grep -qF "cites_outside.h:2" <<<"$out"; then echo "false positive on line 2"; exit 1; fi
echo "house rules check: every planted violation reported"
