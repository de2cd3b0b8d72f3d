// libFuzzer target for ParsePoints (radiopt/output/points_file.h).
//
// Oracles beyond "no crash": a failure is a clean error naming the context,
// and every point accepted has a non-empty name, a finite position and a
// finite unit normal, as the header promises.
//
//   build/sanitize/tests/fuzz/fuzz_points -max_total_time=600 \
//       -dict=testdata/fuzz/json.dict build/sanitize/fuzz-corpus/points testdata/fuzz/points
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "radiopt/output/points_file.h"
#include "tests/fuzz/fuzz_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto points = radiopt::ParsePoints(text, "points.json");
  radiopt_fuzz::CheckCleanError(points.status(), "points.json");
  if (!points.ok()) return 0;
  for (const radiopt::CalculationPoint& p : *points) {
    if (p.name.empty()) radiopt_fuzz::Fail("accepted a point without a name");
    if (!p.position_m.allFinite()) radiopt_fuzz::Fail("accepted a non-finite position");
    if (!p.normal.allFinite() || std::abs(p.normal.norm() - 1.0) > 1e-9)
      radiopt_fuzz::Fail("point '" + p.name + "': normal is not a finite unit vector");
  }
  return 0;
}
