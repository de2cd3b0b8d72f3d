// A scene header that breaks the layering: it includes a later stage.
#include "radiopt/base/status.h"
#include "radiopt/output/image.h"
