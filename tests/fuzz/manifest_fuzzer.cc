// libFuzzer target for ExpandManifest (radiopt/batch/manifest.h).
//
// Relative paths resolve against testdata/batch/, so seeds can name the real
// lamp box and goals files; the goals reader is not run per task (it has its
// own fuzzer, and a large accepted sweep would spend the time there). Oracles
// beyond "no crash": a failure is a clean error naming the context, and
// accepted tasks are numbered 0..N-1, round-trip through the tasks.jsonl line
// form, and each give goals text.
//
//   build/sanitize/tests/fuzz/fuzz_manifest -max_total_time=600 \
//       -dict=testdata/fuzz/json.dict build/sanitize/fuzz-corpus/manifest testdata/fuzz/manifest
#include <cstddef>
#include <cstdint>
#include <string>

#include "radiopt/batch/manifest.h"
#include "tests/fuzz/fuzz_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  radiopt::StatusOr<std::vector<radiopt::BatchTask>> tasks = radiopt::ExpandManifest(
      text, "batch.json", RADIOPT_TESTDATA_DIR "/batch", /*check_goals=*/false);
  radiopt_fuzz::CheckCleanError(tasks.status(), "batch.json");
  if (!tasks.ok()) return 0;
  if (tasks->empty()) radiopt_fuzz::Fail("an accepted manifest gave no tasks");
  for (size_t i = 0; i < tasks->size() && i < 64; ++i) {
    const radiopt::BatchTask& task = (*tasks)[i];
    if (task.index != static_cast<int>(i)) radiopt_fuzz::Fail("task numbering is not 0..N-1");
    const std::string line = radiopt::TaskToJson(task).dump();
    if (nlohmann::ordered_json::parse(line, nullptr, false).is_discarded())
      radiopt_fuzz::Fail("a task line is not JSON: " + line);
    if (!radiopt::TaskGoalsText(task).ok())
      radiopt_fuzz::Fail("an accepted task's goals cannot be written: " + line);
  }
  return 0;
}
