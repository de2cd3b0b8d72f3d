// Planted for tests/house_rules/expect_format_violations.sh: formatted as
// .clang-format says, so the format check must not report it.
#include <cstdio>

int Twice(int x) { return 2 * x; }
