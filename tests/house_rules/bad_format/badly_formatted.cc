// Planted for tests/house_rules/expect_format_violations.sh: NOT formatted
// as .clang-format says (spacing, brace), so the format check must report it.
#include <cstdio>

int  Twice( int x ) {return 2*x;}
