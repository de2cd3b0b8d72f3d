#!/usr/bin/env bash
# Formatting a machine checks (a test in ctest): every C++ file in scope
# matches the repository's .clang-format, as clang-format 14 (Debian 12's
# clang-format package, which setup.sh installs in test mode) writes it.
#
#   tests/house_rules/check_format.sh [--root DIR] [FILE...]   check
#   tests/house_rules/check_format.sh --fix                    reformat the scope in place
#
# Without FILEs the scope is tests/house_rules/format_scope.txt: git
# pathspecs, one a line (# starts a comment), of which every tracked .h and
# .cc file is checked. The planted fixtures of the house-rules tests
# (tests/house_rules/bad_*/) are never in scope: they must stay as they are.
#
# Prints each file that differs (and clang-format's first complaints about
# it) and exits 1 if there is one; exits 2 if clang-format is missing.
set -uo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
fix=0
files=()
while [ $# -gt 0 ]; do
  case "$1" in
    --root) root="$2"; shift 2 ;;
    --fix) fix=1; shift ;;
    *) files+=("$1"); shift ;;
  esac
done
cd "$root" || exit 2

clang_format="${CLANG_FORMAT:-clang-format}"
if ! command -v "$clang_format" >/dev/null; then
  echo "format check: $clang_format not found (Debian: apt-get install clang-format; ./setup.sh test installs it)"
  exit 2
fi
version="$("$clang_format" --version)"
if ! [[ "$version" =~ version\ 14\. ]]; then
  echo "format check: warning: expected clang-format 14 (Debian 12), found: $version"
fi

if [ ${#files[@]} -eq 0 ]; then
  scope=()
  while IFS= read -r line; do
    line="${line%%#*}"
    line="$(echo "$line" | xargs)"
    [ -n "$line" ] && scope+=("$line")
  done < "$here/format_scope.txt"
  if [ ${#scope[@]} -eq 0 ]; then
    echo "format check: tests/house_rules/format_scope.txt lists no pathspec"
    exit 2
  fi
  while IFS= read -r f; do
    case "$f" in
      *.h | *.cc) files+=("$f") ;;
    esac
  done < <(git ls-files -- "${scope[@]}" ':(exclude)tests/house_rules/bad_*')
fi

if [ "$fix" = 1 ]; then
  printf '%s\0' "${files[@]}" | xargs -0 -r "$clang_format" -i --style=file
  echo "format check: reformatted ${#files[@]} file(s)"
  exit 0
fi

bad=0
for f in "${files[@]}"; do
  if ! out="$("$clang_format" --dry-run -Werror --style=file "$f" 2>&1)"; then
    echo "$f: not formatted as .clang-format says (fix: clang-format -i $f)"
    echo "$out" | grep -E '^[^ ].*(error|warning):' | head -3 | sed 's/^/    /'
    bad=$((bad + 1))
  fi
done
if [ "$bad" -gt 0 ]; then
  echo "format check: $bad of ${#files[@]} file(s) not formatted"
  exit 1
fi
echo "format check: ${#files[@]} file(s) formatted"
