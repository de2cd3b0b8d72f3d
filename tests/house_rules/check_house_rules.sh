#!/usr/bin/env bash
# House rules a machine checks (a test in ctest; run by hand as
#   tests/house_rules/check_house_rules.sh [ROOT]).
#
# 1. Layering: a file under radiopt/<stage>/ may include radiopt/<other>/...
#    only when <other> comes no later than <stage> in the pipeline order
#    below (docs/design.md). Tools and tests may include any stage; no library
#    file includes tools/ or tests/.
# 2. Self-contained: code, tests, tools, scripts and docs never point at
#    files outside the repository (a development machine's ../shared folder or
#    its DESIGN.md) or at tracker issue numbers a reader cannot see.
#
# Prints every violation as "file:line: what" and exits 1 if there is one.
set -uo pipefail

root="${1:-$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)}"
cd "$root" || exit 2

stage_order=(base photometry scene hierarchy solve reference perception objective optimize
             output bench studio)
declare -A rank
for i in "${!stage_order[@]}"; do rank[${stage_order[$i]}]=$i; done

violations=0
violation() {
  echo "$1: $2"
  violations=$((violations + 1))
}

# 1. Layering.
while IFS= read -r file; do
  stage="${file#radiopt/}"
  stage="${stage%%/*}"
  if [ -z "${rank[$stage]+set}" ]; then
    violation "$file:1" "stage folder '$stage' is not in the pipeline order (tests/house_rules/check_house_rules.sh, docs/design.md)"
    continue
  fi
  while IFS=: read -r line included; do
    if [[ "$included" =~ ^radiopt/([^/]+)/ ]]; then
      other="${BASH_REMATCH[1]}"
      if [ -n "${rank[$other]+set}" ] && [ "${rank[$other]}" -gt "${rank[$stage]}" ]; then
        violation "$file:$line" "stage '$stage' includes '$included' from the later stage '$other'"
      fi
    elif [[ "$included" =~ ^(tools|tests)/ ]]; then
      violation "$file:$line" "library code includes '$included'"
    fi
  done < <(grep -nE '^[[:space:]]*#[[:space:]]*include[[:space:]]*"' "$file" |
           sed -E 's/^([0-9]+):[^"]*"([^"]+)".*/\1:\2/')
done < <(find radiopt -mindepth 2 -type f \( -name '*.h' -o -name '*.cc' \) | sort)

# 2. References to what is not in the repository.
checked=$(find radiopt tools tests bench testdata docs cmake -type f \
            \( -name '*.h' -o -name '*.cc' -o -name '*.txt' -o -name '*.md' -o -name '*.py' \
               -o -name '*.gp' -o -name '*.sh' -o -name '*.js' -o -name '*.json' \
               -o -name '*.cmake' -o -name '*.in' \) \
            -not -path 'tests/house_rules/*' -not -path '*/node_modules/*' 2>/dev/null | sort)
checked="$checked README.md setup.sh CMakeLists.txt"
while IFS=: read -r file line _; do
  [ -n "$file" ] && violation "$file:$line" "cites DESIGN.md, which is not in the repository (the design notes are docs/design.md)"
done < <(grep -snH 'DESIGN\.md' $checked)
while IFS=: read -r file line _; do
  [ -n "$file" ] && violation "$file:$line" "points outside the repository (../shared)"
done < <(grep -snHE '\.\./shared/|/work/shared' $checked)
while IFS=: read -r file line _; do
  [ -n "$file" ] && violation "$file:$line" "cites a tracker issue number; say what the code does or where it is measured instead"
done < <(grep -snHE '\b[Ii]ssues? #?[0-9]+' $checked)

if [ "$violations" -gt 0 ]; then
  echo "house rules: $violations violation(s)"
  exit 1
fi
echo "house rules: layering and self-containment hold"
