// EULUMDAT reader (see photometry_reader.h for the format and its rules).
#include <algorithm>
#include <cmath>

#include "radiopt/base/error_list.h"
#include "radiopt/base/format.h"
#include "radiopt/photometry/internal/photometry_text.h"
#include "radiopt/photometry/photometry_reader.h"

namespace radiopt {
namespace {

// The text helpers both readers share (internal/photometry_text.h).
using namespace photometry_internal;  // NOLINT(google-build-using-namespace)

// Fixed header lines (1-based, EULUMDAT field numbers).
constexpr int kIsymLine = 3, kMcLine = 4, kNgLine = 6, kLuminaireLine = 9;
constexpr int kLuminousLengthLine = 16, kLuminousWidthLine = 17, kLuminousHeightLine = 18;
constexpr int kLorLine = 23, kConversionLine = 24, kLampSetCountLine = 26;
constexpr int kLinesPerLampSet = 6, kDirectRatioLines = 10;

// The lines of one file, read by field number; the first problem stops it.
class FieldReader {
 public:
  FieldReader(const std::vector<std::string>& lines, ErrorList* errors)
      : lines_(lines), errors_(errors) {}

  bool Has(int line, const std::string& why) {
    if (line <= static_cast<int>(lines_.size())) return true;
    errors_->Add("line " + std::to_string(lines_.size() + 1),
                 "the file ends after line " + std::to_string(lines_.size()) + ", but " + why +
                     " (truncated, or wrong counts)");
    return false;
  }

  bool Number(int line, const std::string& what, double* value) {
    if (!Has(line, what + " should be on line " + std::to_string(line))) return false;
    const std::string_view text = Trim(lines_[line - 1]);
    if (!ParseNumber(text, /*decimal_comma=*/true, value)) {
      errors_->Add("line " + std::to_string(line), what + " is " + Quote(text) + ", not a number");
      return false;
    }
    return true;
  }

  // The number on `line` without any message (false if missing or not a
  // number): the fast path for long runs of values.
  bool QuietNumber(int line, double* value) const {
    return line <= static_cast<int>(lines_.size()) &&
           ParseNumber(Trim(lines_[line - 1]), /*decimal_comma=*/true, value);
  }

  bool Count(int line, const std::string& what, int min, int max, int* value) {
    double v = 0.0;
    if (!Number(line, what, &v)) return false;
    if (v != std::floor(v) || v < min || v > max) {
      errors_->Add("line " + std::to_string(line),
                   what + " is " + FormatNumber(v) + ", expected a whole number from " +
                       std::to_string(min) + " to " + std::to_string(max));
      return false;
    }
    *value = static_cast<int>(v);
    return true;
  }

  std::string Text(int line) const {
    return line <= static_cast<int>(lines_.size()) ? ToUtf8(Trim(lines_[line - 1])) : "";
  }

 private:
  const std::vector<std::string>& lines_;
  ErrorList* errors_;
};

}  // namespace

StatusOr<PhotometricTable> ParseEulumdat(const std::string& text, const std::string& source,
                                         const PhotometryReadOptions& options) {
  ErrorList errors(source);
  const std::vector<std::string> lines = SplitLines(text);
  FieldReader in(lines, &errors);
  PhotometricTable table;
  table.source = source;
  table.format = "EULUMDAT";

  int isym = 0, mc = 0, ng = 0, lamp_sets = 0;
  if (!in.Count(kIsymLine, "Isym (the symmetry indicator)", 0, 4, &isym) ||
      !in.Count(kMcLine, "Mc (the number of C planes)", 1, 3600, &mc) ||
      !in.Count(kNgLine, "Ng (the number of intensities per C plane)", 2, 1801, &ng))
    return errors.ToStatus();
  // "Maker Name (number)": line 1, 9 and 10.
  table.luminaire = in.Text(1);
  const std::string name = in.Text(kLuminaireLine), number = in.Text(kLuminaireLine + 1);
  if (!name.empty()) table.luminaire += (table.luminaire.empty() ? "" : " ") + name;
  if (!number.empty() && name.find(number) == std::string::npos)
    table.luminaire += " (" + number + ")";
  double luminous_length = 0, luminous_width = 0, lor_percent = 0, conversion = 0;
  if (!in.Number(kLuminousLengthLine, "the luminous area length or diameter (mm)",
                 &luminous_length) ||
      !in.Number(kLuminousWidthLine, "the luminous area width (mm)", &luminous_width))
    return errors.ToStatus();
  double luminous_height = 0;
  for (int k = 0; k < 4; ++k) {
    double h = 0;
    if (!in.Number(kLuminousHeightLine + k, "a luminous area height (mm)", &h))
      return errors.ToStatus();
    luminous_height = std::max(luminous_height, std::abs(h));
  }
  if (!in.Number(kLorLine, "the light output ratio LOR (%)", &lor_percent) ||
      !in.Number(kConversionLine, "the intensity conversion factor", &conversion) ||
      !in.Count(kLampSetCountLine, "the number of lamp sets", 1, 1000, &lamp_sets))
    return errors.ToStatus();
  if (lor_percent < 0.0 || lor_percent > 100.0) {
    errors.Add("line " + std::to_string(kLorLine),
               "the light output ratio is " + FormatNumber(lor_percent) + " %, outside [0, 100]");
  }
  if (!(conversion > 0.0)) {
    errors.Add("line " + std::to_string(kConversionLine),
               "the intensity conversion factor is " + FormatNumber(conversion) + ", expected > 0");
  }
  if (options.eulumdat_lamp_set < 0 || options.eulumdat_lamp_set >= lamp_sets) {
    errors.Add("line " + std::to_string(kLampSetCountLine),
               "lamp set " + std::to_string(options.eulumdat_lamp_set + 1) +
                   " was asked for, the file has " + std::to_string(lamp_sets));
  }
  if (!errors.empty()) return errors.ToStatus();

  // The chosen lamp set: count, type, flux, colour temperature, CRI, watts.
  const int set_line = kLampSetCountLine + 1 + kLinesPerLampSet * options.eulumdat_lamp_set;
  double lamp_count = 0, lamp_flux = 0, watts = 0;
  if (!in.Number(set_line, "the number of lamps", &lamp_count) ||
      !in.Number(set_line + 2, "the total lamp flux (lm)", &lamp_flux) ||
      !in.Number(set_line + 5, "the lamp set's wattage (W)", &watts))
    return errors.ToStatus();
  if (lamp_count == 0.0) {
    errors.Add("line " + std::to_string(set_line), "the number of lamps is 0");
  }
  if (!(lamp_flux > 0.0)) {
    errors.Add("line " + std::to_string(set_line + 2),
               "the total lamp flux is " + FormatNumber(lamp_flux) + " lm, expected > 0");
  }
  if (watts < 0.0) {
    errors.Add("line " + std::to_string(set_line + 5),
               "the wattage is negative (" + FormatNumber(watts) + " W)");
  }
  if (!errors.empty()) return errors.ToStatus();

  const int c_line = kLampSetCountLine + kLinesPerLampSet * lamp_sets + kDirectRatioLines + 1;
  const int gamma_line = c_line + mc;
  const int values_line = gamma_line + ng;
  // Which planes are stored (first index into the C angles and count).
  int first_plane = 0, plane_count = mc;
  switch (isym) {
    case 1:
      plane_count = 1;
      break;
    case 2:
    case 3:
      plane_count = mc / 2 + 1;
      break;
    case 4:
      plane_count = mc / 4 + 1;
      break;
    default:
      break;
  }
  double dc = 0;
  if (!in.Number(kMcLine + 1, "Dc (the distance between C planes)", &dc)) return errors.ToStatus();
  if (dc > 0.0 && mc > 1 && std::abs(mc * dc - 360.0) > 1e-6) {
    errors.Add("line " + std::to_string(kMcLine),
               "Mc " + std::to_string(mc) + " planes × Dc " + FormatNumber(dc) + " degrees = " +
                   FormatNumber(mc * dc) + ", not 360: Mc (line 4) or Dc (line 5) is wrong");
    return errors.ToStatus();
  }
  if ((isym == 2 || isym == 3) && mc % 2 != 0) {
    errors.Add(
        "line " + std::to_string(kMcLine),
        "Isym " + std::to_string(isym) + " needs an even Mc, the file has " + std::to_string(mc));
  }
  if ((isym == 3 || isym == 4) && mc % 4 != 0) {
    errors.Add("line " + std::to_string(kMcLine), "Isym " + std::to_string(isym) +
                                                      " needs Mc divisible by 4, the file has " +
                                                      std::to_string(mc));
  }
  if (!errors.empty()) return errors.ToStatus();
  const int end_line = values_line + plane_count * ng - 1;
  if (!in.Has(end_line, "its counts (Mc " + std::to_string(mc) + ", Ng " + std::to_string(ng) +
                            ", " + std::to_string(lamp_sets) + " lamp sets, Isym " +
                            std::to_string(isym) + ": " + std::to_string(plane_count) +
                            " stored planes) need " + std::to_string(end_line) + " lines"))
    return errors.ToStatus();

  std::vector<double> c_all(mc), gamma(ng);
  for (int i = 0; i < mc; ++i) {
    if (!in.Number(c_line + i, "C angle " + std::to_string(i + 1), &c_all[i]))
      return errors.ToStatus();
    if (c_all[i] < 0.0 || c_all[i] >= 360.0 || (i > 0 && !(c_all[i] > c_all[i - 1]))) {
      errors.Add("line " + std::to_string(c_line + i),
                 "C angle " + std::to_string(i + 1) + " is " + FormatNumber(c_all[i]) +
                     "; C angles must increase from 0 and stay below 360");
      return errors.ToStatus();
    }
  }
  for (int i = 0; i < ng; ++i) {
    if (!in.Number(gamma_line + i, "gamma angle " + std::to_string(i + 1), &gamma[i]))
      return errors.ToStatus();
    if (gamma[i] < 0.0 || gamma[i] > 180.0 || (i > 0 && !(gamma[i] > gamma[i - 1]))) {
      errors.Add("line " + std::to_string(gamma_line + i),
                 "gamma angle " + std::to_string(i + 1) + " is " + FormatNumber(gamma[i]) +
                     "; gamma angles must increase within [0, 180]");
      return errors.ToStatus();
    }
  }
  if (isym == 3) {
    // Isym 3 stores C90 to C270 (as DIALux writes it).
    const auto it = std::find(c_all.begin(), c_all.end(), 90.0);
    first_plane = static_cast<int>(it - c_all.begin());
    if (it == c_all.end() || first_plane + plane_count > mc) {
      errors.Add("line " + std::to_string(c_line),
                 "Isym 3 stores the planes C90 to C270, but the C angles have no 90 followed by " +
                     std::to_string(plane_count - 1) + " more");
      return errors.ToStatus();
    }
  }
  std::vector<double> stored_c(c_all.begin() + first_plane,
                               c_all.begin() + first_plane + plane_count);
  static constexpr PhotometricSymmetry kSymmetries[] = {
      PhotometricSymmetry::kNone, PhotometricSymmetry::kAxial, PhotometricSymmetry::kAboutC0C180,
      PhotometricSymmetry::kAboutC90C270, PhotometricSymmetry::kQuadrants};
  const PhotometricSymmetry symmetry = kSymmetries[isym];
  if (symmetry != PhotometricSymmetry::kAxial) {
    double first = 0, last = 0;
    StoredCRangeDeg(symmetry, &first, &last);
    const bool fits = stored_c.front() == first &&
                      (symmetry == PhotometricSymmetry::kNone || stored_c.back() == last);
    if (!fits) {
      errors.Add("line " + std::to_string(c_line + first_plane),
                 "Isym " + std::to_string(isym) + " stores C " + FormatNumber(first) + " to " +
                     FormatNumber(last) + ", but the stored planes run from C " +
                     FormatNumber(stored_c.front()) + " to " + FormatNumber(stored_c.back()));
      return errors.ToStatus();
    }
  } else {
    stored_c = {0.0};
  }

  const double cd_per_value = std::abs(lamp_flux) / 1000.0 * conversion;
  std::vector<double> values(static_cast<size_t>(plane_count) * ng);
  for (int p = 0; p < plane_count; ++p) {
    for (int g = 0; g < ng; ++g) {
      const int line = values_line + p * ng + g;
      double v = 0.0;
      auto what = [&] {
        return "the intensity at C " + FormatNumber(c_all[first_plane + p]) + ", gamma " +
               FormatNumber(gamma[g]);
      };
      if (!in.QuietNumber(line, &v) && !in.Number(line, what(), &v)) return errors.ToStatus();
      if (v < 0.0) {
        errors.Add("line " + std::to_string(line),
                   what() + " is negative (" + FormatNumber(v) + ")");
        return errors.ToStatus();
      }
      values[static_cast<size_t>(p) * ng + g] = v * cd_per_value;
    }
  }
  for (size_t line = end_line + 1; line <= lines.size(); ++line) {
    if (!Trim(lines[line - 1]).empty()) {
      errors.Add("line " + std::to_string(line),
                 "text after the last intensity (line " + std::to_string(end_line) +
                     "); the counts (Mc, Ng, Isym, lamp sets) do not match the data");
      return errors.ToStatus();
    }
  }
  table.luminous_length_m = std::abs(luminous_length) / 1000.0;
  table.luminous_width_m =
      luminous_width == 0.0 ? table.luminous_length_m : std::abs(luminous_width) / 1000.0;
  table.luminous_height_m = luminous_height / 1000.0;
  table.lamp_flux_lm = std::abs(lamp_flux);
  table.light_output_ratio = lor_percent / 100.0;
  table.input_power_w = watts;
  const Status built = table.SetFromStoredPlanes(symmetry, stored_c, gamma, values);
  if (!built.ok()) return built;
  return table;
}

}  // namespace radiopt
