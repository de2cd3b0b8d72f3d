// Whole-file reading and atomic writing (base/).
//
// Outputs are written whole or not at all: WriteFileAtomically writes to a
// temporary file beside the target and renames it into place, so a killed
// run never leaves a half-written file and readers never see one.
#ifndef RADIOPT_BASE_FILE_UTIL_H_
#define RADIOPT_BASE_FILE_UTIL_H_

#include <string>

#include "radiopt/base/status.h"

namespace radiopt {

// NotFound if the file cannot be opened; the message names the path.
StatusOr<std::string> ReadFileToString(const std::string& path);

// Unavailable if the temporary file cannot be written or renamed.
Status WriteFileAtomically(const std::string& path, const std::string& contents);

// Creates `dir` and its parents if missing; Unavailable on failure.
Status MakeDirectories(const std::string& dir);

}  // namespace radiopt

#endif  // RADIOPT_BASE_FILE_UTIL_H_
