// libFuzzer target for the photometry readers ParseIes and ParseEulumdat
// (radiopt/photometry/photometry_reader.h); every input goes through both.
//
// Oracles beyond "no crash": a failure is a clean error naming the file
// (Unimplemented is allowed too: IES types A and B), and every table accepted
// has ascending angles, finite non-negative intensities, a finite
// non-negative flux equal to a fresh integration, and lookups that stay
// within [0, max intensity].
//
//   build/sanitize/tests/fuzz/fuzz_photometry -max_total_time=600 \
//       -dict=testdata/fuzz/photometry.dict build/sanitize/fuzz-corpus/photometry \
//       testdata/fuzz/photometry
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "radiopt/photometry/photometry_reader.h"
#include "tests/fuzz/fuzz_checks.h"

namespace {

void CheckTable(const radiopt::StatusOr<radiopt::PhotometricTable>& table,
                const std::string& context) {
  if (!table.ok()) {
    if (table.status().code() == radiopt::StatusCode::kUnimplemented) {
      radiopt_fuzz::CheckCleanError(radiopt::InvalidArgumentError(table.status().message()),
                                    context);
    } else {
      radiopt_fuzz::CheckCleanError(table.status(), context);
    }
    return;
  }
  const radiopt::PhotometricTable& t = *table;
  if (t.gamma_deg.size() < 2 || t.c_deg.empty()) radiopt_fuzz::Fail("accepted an empty table");
  if (t.intensity_cd.size() != t.c_deg.size() * t.gamma_deg.size())
    radiopt_fuzz::Fail("table size does not match its angles");
  for (size_t i = 1; i < t.c_deg.size(); ++i)
    if (!(t.c_deg[i] > t.c_deg[i - 1])) radiopt_fuzz::Fail("C angles do not increase");
  for (size_t i = 1; i < t.gamma_deg.size(); ++i)
    if (!(t.gamma_deg[i] > t.gamma_deg[i - 1])) radiopt_fuzz::Fail("gamma angles do not increase");
  for (const double v : t.intensity_cd)
    if (!std::isfinite(v) || v < 0.0) radiopt_fuzz::Fail("accepted a bad intensity");
  if (!std::isfinite(t.flux_lm) || t.flux_lm < 0.0) radiopt_fuzz::Fail("flux not finite or < 0");
  const double again = t.IntegrateFluxLm();
  if (std::abs(again - t.flux_lm) > 1e-9 * std::max(1.0, t.flux_lm))
    radiopt_fuzz::Fail("stored flux differs from a fresh integration");
  const double max_cd = t.MaxIntensityCd();
  for (double c = -30.0; c <= 390.0; c += 37.0) {
    for (double g = 0.0; g <= 180.0; g += 13.0) {
      const double v = t.IntensityCd(c, g);
      if (!std::isfinite(v) || v < 0.0 || v > max_cd * (1 + 1e-12))
        radiopt_fuzz::Fail("interpolated intensity outside [0, max]");
    }
  }
  if (!std::isfinite(t.input_power_w) || t.input_power_w < 0.0)
    radiopt_fuzz::Fail("accepted a bad input power");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  radiopt::PhotometryReadOptions options;
  // A tilt file named in the input: "t.tlt" exists (valid tilt data), any
  // other name does not.
  options.read_tilt_file = [](const std::string& name) -> radiopt::StatusOr<std::string> {
    if (name == "t.tlt") return std::string("1\n2\n0 90\n1 0.5\n");
    return radiopt::NotFoundError(name + ": no such file");
  };
  CheckTable(radiopt::ParseIes(text, "fuzz.ies", options), "fuzz.ies");
  CheckTable(radiopt::ParseEulumdat(text, "fuzz.ldt", options), "fuzz.ldt");
  return 0;
}
