#include "radiopt/base/error_list.h"

#include <cstdio>
#include <sstream>

namespace radiopt {

std::string EscapeControlCharacters(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out;
}

void ErrorList::Add(std::string_view where, std::string_view what) {
  lines_.push_back(Prefix() + EscapeControlCharacters(where) + ": " +
                   EscapeControlCharacters(what));
}

void ErrorList::AddFileLevel(std::string_view what) {
  lines_.push_back(Prefix() + EscapeControlCharacters(what));
}

void ErrorList::AddLinesOf(const Status& status) {
  if (status.ok()) return;
  std::istringstream in{std::string(status.message())};
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines_.push_back(line);
}

Status ErrorList::ToStatus(StatusCode code) const {
  if (lines_.empty()) return OkStatus();
  std::string message;
  for (size_t i = 0; i < lines_.size(); ++i) message += (i ? "\n" : "") + lines_[i];
  return Status(code, std::move(message));
}

}  // namespace radiopt
