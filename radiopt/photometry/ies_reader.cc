// IES LM-63 reader (see photometry_reader.h for the format and its rules).
#include <algorithm>
#include <cmath>
#include <string_view>

#include "radiopt/base/error_list.h"
#include "radiopt/base/format.h"
#include "radiopt/photometry/internal/photometry_text.h"
#include "radiopt/photometry/photometry_reader.h"

namespace radiopt {
namespace {

// The text helpers both readers share (internal/photometry_text.h).
using namespace photometry_internal;  // NOLINT(google-build-using-namespace)

std::string LineLabel(int line) { return "line " + std::to_string(line); }

// Upper-case copy of ASCII text (keywords and TILT values are case-blind).
std::string Upper(std::string_view text) {
  std::string out(text);
  for (char& c : out)
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  return out;
}

struct Token {
  std::string_view text;
  int line = 0;  // 1-based.
};

// The numbers of an IES file after its TILT line: separated by blanks, tabs,
// commas or line ends. Reads them one at a time, so that the first problem
// stops the reader with a message naming its line.
class NumberStream {
 public:
  NumberStream(const std::vector<std::string>& lines, size_t first_line, ErrorList* errors)
      : errors_(errors) {
    for (size_t i = first_line; i < lines.size(); ++i) {
      const std::string& line = lines[i];
      size_t pos = 0;
      while (pos < line.size()) {
        while (pos < line.size() && IsSeparator(line[pos])) ++pos;
        size_t end = pos;
        while (end < line.size() && !IsSeparator(line[end])) ++end;
        if (end > pos)
          tokens_.push_back(
              {std::string_view(line).substr(pos, end - pos), static_cast<int>(i + 1)});
        pos = end;
      }
    }
    last_line_ = static_cast<int>(lines.size());
  }

  size_t remaining() const { return tokens_.size() - next_; }
  // Line of the next number (or of the file's end).
  int line() const { return next_ < tokens_.size() ? tokens_[next_].line : last_line_; }

  bool Number(const std::string& what, double* value) {
    if (next_ >= tokens_.size()) {
      errors_->Add(LineLabel(last_line_), "the file ends where " + what +
                                              " should follow (truncated, or a count too large)");
      return false;
    }
    const Token& token = tokens_[next_];
    if (!ParseNumber(token.text, /*decimal_comma=*/false, value)) {
      errors_->Add(LineLabel(token.line), what + " is " + Quote(token.text) + ", not a number");
      return false;
    }
    last_read_line_ = token.line;
    ++next_;
    return true;
  }

  // The next number without any message (false, nothing consumed, if it is
  // missing or not a number): the fast path for long runs of values.
  bool QuietNumber(double* value) {
    if (next_ >= tokens_.size() || !ParseNumber(tokens_[next_].text, false, value)) return false;
    last_read_line_ = tokens_[next_++].line;
    return true;
  }

  // A whole number in [min, max].
  bool Count(const std::string& what, int min, int max, int* value) {
    double v = 0.0;
    if (!Number(what, &v)) return false;
    if (v != std::floor(v) || v < min || v > max) {
      errors_->Add(LineLabel(last_read_line_),
                   what + " is " + FormatNumber(v) + ", expected a whole number from " +
                       std::to_string(min) + " to " + std::to_string(max));
      return false;
    }
    *value = static_cast<int>(v);
    return true;
  }

  int last_read_line() const { return last_read_line_; }

 private:
  static bool IsSeparator(char c) {
    return c == ' ' || c == '\t' || c == ',' || c == '\v' || c == '\f' || c == '\x1a';
  }

  ErrorList* errors_;
  std::vector<Token> tokens_;
  size_t next_ = 0;
  int last_line_ = 0;
  int last_read_line_ = 0;
};

// Angles that must increase; `what` names them ("vertical angle").
bool ReadAngles(NumberStream* in, ErrorList* errors, const std::string& what, int count,
                double min_deg, double max_deg, std::vector<double>* angles) {
  angles->clear();
  for (int i = 0; i < count; ++i) {
    double a = 0.0;
    if (!in->Number(what + " " + std::to_string(i + 1) + " of " + std::to_string(count), &a))
      return false;
    if (a < min_deg || a > max_deg) {
      errors->Add(LineLabel(in->last_read_line()), what + " " + std::to_string(i + 1) + " is " +
                                                       FormatNumber(a) + " degrees, outside [" +
                                                       FormatNumber(min_deg) + ", " +
                                                       FormatNumber(max_deg) + "]");
      return false;
    }
    if (!angles->empty() && !(a > angles->back())) {
      errors->Add(LineLabel(in->last_read_line()), what + " " + std::to_string(i + 1) + " (" +
                                                       FormatNumber(a) +
                                                       ") does not increase from the one before (" +
                                                       FormatNumber(angles->back()) + ")");
      return false;
    }
    angles->push_back(a);
  }
  return true;
}

// Tilt data (LM-63-2002 §3.3): geometry, pair count, angles, factors.
bool ReadTilt(NumberStream* in, ErrorList* errors, TiltTable* tilt) {
  int pairs = 0;
  if (!in->Count("the tilt lamp-to-luminaire geometry", 1, 3, &tilt->lamp_to_luminaire_geometry))
    return false;
  if (!in->Count("the number of tilt angles", 1, 1 << 20, &pairs)) return false;
  if (in->remaining() < 2 * static_cast<size_t>(pairs)) {
    errors->Add(LineLabel(in->last_read_line()), "the tilt data announce " + std::to_string(pairs) +
                                                     " angles and factors but only " +
                                                     std::to_string(in->remaining()) +
                                                     " numbers follow");
    return false;
  }
  if (!ReadAngles(in, errors, "tilt angle", pairs, 0.0, 180.0, &tilt->angle_deg)) return false;
  tilt->factor.clear();
  for (int i = 0; i < pairs; ++i) {
    double f = 0.0;
    if (!in->Number("tilt factor " + std::to_string(i + 1), &f)) return false;
    if (f < 0.0) {
      errors->Add(LineLabel(in->last_read_line()), "tilt factor " + std::to_string(i + 1) +
                                                       " is negative (" + FormatNumber(f) + ")");
      return false;
    }
    tilt->factor.push_back(f);
  }
  return true;
}

// The LM-63 edition named on line 1, or "" for the 1986 edition (no line).
std::string Edition(std::string_view first_line) {
  const std::string upper = Upper(Trim(first_line));
  if (upper == "IESNA91") return "IES LM-63-1991";
  for (const char* prefix : {"IESNA:LM-63-", "IES:LM-63-", "IESNA:"}) {
    const std::string p = prefix;
    if (upper.compare(0, p.size(), p) == 0) {
      const std::string rest(Trim(std::string_view(upper).substr(p.size())));
      return p == "IESNA:" ? "IES " + rest : "IES LM-63-" + rest;
    }
  }
  return "";
}

}  // namespace

StatusOr<PhotometricTable> ParseIes(const std::string& text, const std::string& source,
                                    const PhotometryReadOptions& options) {
  ErrorList errors(source);
  const std::vector<std::string> lines = SplitLines(text);
  PhotometricTable table;
  table.source = source;
  if (lines.empty()) {
    errors.Add("line 1", "the file is empty");
    return errors.ToStatus();
  }
  const std::string edition = lines.empty() ? "" : Edition(lines[0]);
  table.format = edition.empty() ? "IES LM-63-1986" : edition;
  // 1991 and 1995 scale candela by the ballast-lamp photometric factor; 2002
  // turned that field into "future use" and 2019 into the file generation type.
  const bool has_ballast_lamp_factor =
      table.format == "IES LM-63-1991" || table.format == "IES LM-63-1995";

  // Keyword lines up to TILT=.
  size_t tilt_line = lines.size();
  std::string lumcat, luminaire, lamp, *previous = nullptr;
  for (size_t i = edition.empty() ? 0 : 1; i < lines.size(); ++i) {
    const std::string_view line = Trim(lines[i]);
    if (Upper(line.substr(0, 5)) == "TILT=") {
      tilt_line = i;
      break;
    }
    if (line.size() < 2 || line[0] != '[') continue;  // Free text (1986) or blank.
    const size_t close = line.find(']');
    if (close == std::string_view::npos) continue;
    const std::string key = Upper(line.substr(1, close - 1));
    const std::string value = ToUtf8(Trim(line.substr(close + 1)));
    if (key == "MORE") {
      if (previous) *previous += (previous->empty() ? "" : " ") + value;
      continue;
    }
    previous = key == "LUMCAT"      ? &lumcat
               : key == "LUMINAIRE" ? &luminaire
               : key == "LAMP"      ? &lamp
                                    : nullptr;
    if (previous) *previous = value;
  }
  table.luminaire = !lumcat.empty() ? lumcat : !luminaire.empty() ? luminaire : lamp;
  if (tilt_line == lines.size()) {
    errors.Add(LineLabel(static_cast<int>(lines.size())),
               "the file ends without a TILT= line (TILT=NONE, TILT=INCLUDE or TILT=<file> "
               "must come before the photometric data); is this an IES LM-63 file?");
    return errors.ToStatus();
  }
  const int tilt_line_number = static_cast<int>(tilt_line + 1);
  const std::string tilt_value(Trim(Trim(lines[tilt_line]).substr(5)));
  NumberStream in(lines, tilt_line + 1, &errors);
  if (Upper(tilt_value) == "INCLUDE") {
    if (!ReadTilt(&in, &errors, &table.tilt)) return errors.ToStatus();
  } else if (Upper(tilt_value) != "NONE") {
    if (tilt_value.empty()) {
      errors.Add(LineLabel(tilt_line_number), "TILT= names nothing (NONE, INCLUDE or a file)");
      return errors.ToStatus();
    }
    if (!options.read_tilt_file) {
      errors.Add(LineLabel(tilt_line_number),
                 "TILT=" + tilt_value +
                     " names a tilt file, and this reader was given no way "
                     "to read files (read the .ies with ReadPhotometryFile)");
      return errors.ToStatus();
    }
    StatusOr<std::string> tilt_text = options.read_tilt_file(tilt_value);
    if (!tilt_text.ok()) {
      errors.Add(
          LineLabel(tilt_line_number),
          "tilt file " + Quote(tilt_value) + " cannot be read: " + tilt_text.status().message());
      return errors.ToStatus(tilt_text.status().code());
    }
    const std::vector<std::string> tilt_lines = SplitLines(*tilt_text);
    ErrorList tilt_errors(source + ": tilt file " + tilt_value);
    NumberStream tilt_in(tilt_lines, 0, &tilt_errors);
    if (!ReadTilt(&tilt_in, &tilt_errors, &table.tilt)) return tilt_errors.ToStatus();
  }

  double lamps = 0, lumens_per_lamp = 0, multiplier = 0, width = 0, length = 0, height = 0;
  int vertical_count = 0, horizontal_count = 0, units = 0;
  if (!in.Number("the number of lamps", &lamps)) return errors.ToStatus();
  const int counts_line = in.last_read_line();
  if (!in.Number("the lumens per lamp", &lumens_per_lamp)) return errors.ToStatus();
  if (!in.Number("the candela multiplier", &multiplier)) return errors.ToStatus();
  if (!in.Count("the number of vertical angles", 2, 1 << 20, &vertical_count))
    return errors.ToStatus();
  if (!in.Count("the number of horizontal angles", 1, 1 << 20, &horizontal_count))
    return errors.ToStatus();
  {
    double type = 0;
    if (!in.Number("the photometric type", &type)) return errors.ToStatus();
    if (type == 2.0 || type == 3.0) {
      errors.Add(LineLabel(in.last_read_line()),
                 std::string("photometric type ") + (type == 2.0 ? "2 (type B" : "3 (type A") +
                     ", floodlights and automotive) is not supported; radiopt reads type C (1)");
      return errors.ToStatus(StatusCode::kUnimplemented);
    }
    if (type != 1.0) {
      errors.Add(LineLabel(in.last_read_line()), "unknown photometric type " + FormatNumber(type) +
                                                     " (1 = type C, 2 = type B, 3 = type A)");
      return errors.ToStatus();
    }
  }
  if (!in.Count("the units type (1 feet, 2 metres)", 1, 2, &units)) return errors.ToStatus();
  if (!in.Number("the luminous width", &width) || !in.Number("the luminous length", &length) ||
      !in.Number("the luminous height", &height))
    return errors.ToStatus();
  if (lamps <= 0) {
    errors.Add(LineLabel(counts_line),
               "the number of lamps is " + FormatNumber(lamps) + ", expected a positive number");
  }
  if (lumens_per_lamp != -1.0 && !(lumens_per_lamp > 0.0)) {
    errors.Add(LineLabel(counts_line), "the lumens per lamp are " + FormatNumber(lumens_per_lamp) +
                                           ", expected a positive number or -1 (absolute "
                                           "photometry)");
  }
  if (!(multiplier > 0.0)) {
    errors.Add(LineLabel(counts_line),
               "the candela multiplier is " + FormatNumber(multiplier) + ", expected > 0");
  }
  if (!errors.empty()) return errors.ToStatus();
  double ballast_factor = 0, second_factor = 0, watts = 0;
  if (!in.Number("the ballast factor", &ballast_factor) ||
      !in.Number("the ballast-lamp factor (future use)", &second_factor) ||
      !in.Number("the input watts", &watts))
    return errors.ToStatus();
  const int factors_line = in.last_read_line();
  if (!(ballast_factor > 0.0)) {
    errors.Add(LineLabel(factors_line),
               "the ballast factor is " + FormatNumber(ballast_factor) + ", expected > 0");
  }
  if (has_ballast_lamp_factor && !(second_factor > 0.0)) {
    errors.Add(LineLabel(factors_line), "the ballast-lamp photometric factor is " +
                                            FormatNumber(second_factor) + ", expected > 0");
  }
  if (watts < 0.0) {
    errors.Add(LineLabel(factors_line),
               "the input watts are negative (" + FormatNumber(watts) + ")");
  }
  if (!errors.empty()) return errors.ToStatus();

  // Compare the counts with what the file holds before allocating anything.
  const size_t needed = static_cast<size_t>(vertical_count) + horizontal_count +
                        static_cast<size_t>(vertical_count) * horizontal_count;
  if (in.remaining() < needed) {
    errors.Add(LineLabel(counts_line),
               "the counts here (" + std::to_string(vertical_count) + " vertical × " +
                   std::to_string(horizontal_count) + " horizontal angles) call for " +
                   std::to_string(needed) + " more numbers, but the file has only " +
                   std::to_string(in.remaining()) + " (truncated, or wrong counts)");
    return errors.ToStatus();
  }
  std::vector<double> vertical, horizontal;
  if (!ReadAngles(&in, &errors, "vertical angle", vertical_count, 0.0, 180.0, &vertical) ||
      !ReadAngles(&in, &errors, "horizontal angle", horizontal_count, 0.0, 360.0, &horizontal))
    return errors.ToStatus();
  const int horizontal_line = in.last_read_line();
  const double h0 = horizontal.front(), h1 = horizontal.back();
  PhotometricSymmetry symmetry = PhotometricSymmetry::kNone;
  if (horizontal_count == 1 && h0 == 0.0) {
    symmetry = PhotometricSymmetry::kAxial;
  } else if (h0 == 0.0 && h1 == 90.0) {
    symmetry = PhotometricSymmetry::kQuadrants;
  } else if (h0 == 0.0 && h1 == 180.0) {
    symmetry = PhotometricSymmetry::kAboutC0C180;
  } else if (h0 == 90.0 && h1 == 270.0) {
    symmetry = PhotometricSymmetry::kAboutC90C270;
  } else if (h0 == 0.0 && h1 > 180.0 && h1 <= 360.0) {
    symmetry = PhotometricSymmetry::kNone;
  } else {
    errors.Add(LineLabel(horizontal_line),
               "horizontal angles from " + FormatNumber(h0) + " to " + FormatNumber(h1) +
                   " fit no type C symmetry (0 only; 0 to 90; 0 to 180; 90 to 270; 0 to 360)");
    return errors.ToStatus();
  }
  const double scale =
      multiplier * ballast_factor * (has_ballast_lamp_factor ? second_factor : 1.0);
  std::vector<double> values;
  values.reserve(static_cast<size_t>(vertical_count) * horizontal_count);
  for (int h = 0; h < horizontal_count; ++h) {
    for (int v = 0; v < vertical_count; ++v) {
      double cd = 0.0;
      auto what = [&] {
        return "the candela value at horizontal angle " + FormatNumber(horizontal[h]) +
               ", vertical angle " + FormatNumber(vertical[v]);
      };
      if (!in.QuietNumber(&cd) && !in.Number(what(), &cd)) return errors.ToStatus();
      if (cd < 0.0) {
        errors.Add(LineLabel(in.last_read_line()),
                   what() + " is negative (" + FormatNumber(cd) + ")");
        return errors.ToStatus();
      }
      values.push_back(cd * scale);
    }
  }
  if (in.remaining() > 0) {
    errors.Add(LineLabel(in.line()),
               std::to_string(in.remaining()) +
                   " more numbers follow the last candela value; the counts on line " +
                   std::to_string(counts_line) + " (" + std::to_string(vertical_count) + " × " +
                   std::to_string(horizontal_count) + ") do not match the data");
    return errors.ToStatus();
  }
  const double metres = units == 1 ? 0.3048 : 1.0;
  table.luminous_width_m = std::abs(width) * metres;
  table.luminous_length_m = std::abs(length) * metres;
  table.luminous_height_m = std::abs(height) * metres;
  table.lamp_flux_lm = lumens_per_lamp > 0.0 ? lamps * lumens_per_lamp : 0.0;
  table.input_power_w = watts;
  const Status built = table.SetFromStoredPlanes(symmetry, horizontal, vertical, values);
  if (!built.ok()) return built;
  return table;
}

}  // namespace radiopt
