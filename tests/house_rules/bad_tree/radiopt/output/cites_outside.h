// Formulas as in DESIGN.md (not in the repository), see issue 12.
#include "radiopt/scene/scene.h"
#include "tools/flag_syntax.h"
