// ErrorList: the one-problem-per-line error messages of radiopt's readers.
//
// A reader reports every problem it finds in one file at once, each on its
// own line that starts with the file's name, so a designer can fix them all
// in one go and a script can grep them:
//
//   ErrorList errors("goals.json");
//   errors.Add("constraints[2].min", "must be a number");
//   return errors.ToStatus();   // OK if nothing was added
//
// User text (keys, node names) is embedded with its control characters
// escaped ("a\nb" becomes the four characters a \ n b), so no name can break
// a message into lines that do not start with the file's name.
//
// Thread safety: a value; use one ErrorList per thread.
#ifndef RADIOPT_BASE_ERROR_LIST_H_
#define RADIOPT_BASE_ERROR_LIST_H_

#include <string>
#include <string_view>
#include <vector>

#include "radiopt/base/status.h"

namespace radiopt {

// `text` with newline, tab and the other C0 controls and DEL written as
// \n, \t and \xNN; everything else (UTF-8 included) unchanged.
std::string EscapeControlCharacters(std::string_view text);

class ErrorList {
 public:
  // `context` (usually the file's name) starts every line; may be empty.
  explicit ErrorList(std::string context) : context_(std::move(context)) {}

  // Adds "context: where: what" with `where` and `what` escaped.
  void Add(std::string_view where, std::string_view what);
  // Adds "context: what" for problems of the whole file.
  void AddFileLevel(std::string_view what);
  // Adds the lines of `status`'s message as they are (they already start
  // with the context and are escaped, e.g. from another ErrorList).
  void AddLinesOf(const Status& status);

  bool empty() const { return lines_.empty(); }
  size_t size() const { return lines_.size(); }
  const std::string& context() const { return context_; }

  // OK if empty, else `code` with the lines joined by '\n'.
  Status ToStatus(StatusCode code = StatusCode::kInvalidArgument) const;

 private:
  std::string Prefix() const { return context_.empty() ? std::string() : context_ + ": "; }

  std::string context_;
  std::vector<std::string> lines_;
};

}  // namespace radiopt

#endif  // RADIOPT_BASE_ERROR_LIST_H_
