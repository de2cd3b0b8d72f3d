// Text helpers shared by the IES and EULUMDAT readers (photometry/; not
// installed): line splitting for CR LF, LF and CR files, Latin-1 text to
// UTF-8, and locale-independent number parsing.
#ifndef RADIOPT_PHOTOMETRY_INTERNAL_PHOTOMETRY_TEXT_H_
#define RADIOPT_PHOTOMETRY_INTERNAL_PHOTOMETRY_TEXT_H_

#include <string>
#include <string_view>
#include <vector>

namespace radiopt {
namespace photometry_internal {

// The lines of `text` without their CR LF, LF or CR ends.
std::vector<std::string> SplitLines(const std::string& text);

// `text` without leading and trailing blanks (space, tab, CR, LF, VT, FF).
std::string_view Trim(std::string_view text);

// `text` unchanged if it is valid UTF-8, else read as Latin-1 (ISO 8859-1,
// what older photometry software writes) and converted to UTF-8.
std::string ToUtf8(std::string_view text);

// The whole of `token` as a finite number ("12", "-1", ".21", "1.5e3",
// "+2"); with `decimal_comma`, "12,5" is 12.5. False for anything else.
bool ParseNumber(std::string_view token, bool decimal_comma, double* value);

// `token` quoted for a message, cut to 40 characters.
std::string Quote(std::string_view token);

}  // namespace photometry_internal
}  // namespace radiopt

#endif  // RADIOPT_PHOTOMETRY_INTERNAL_PHOTOMETRY_TEXT_H_
