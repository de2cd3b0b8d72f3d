// Manifest expansion, task index selection, resume and merge (batch/).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>

#include "radiopt/base/file_util.h"
#include "radiopt/batch/cluster_scripts.h"
#include "radiopt/batch/manifest.h"
#include "radiopt/batch/merge.h"
#include "radiopt/batch/product_scene.h"
#include "radiopt/batch/task_run.h"
#include "radiopt/photometry/photometry_reader.h"
#include "radiopt/scene/gltf_reader.h"

namespace radiopt {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

const std::string kBatchData = RADIOPT_TESTDATA_DIR "/batch";

std::string TempDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("radiopt_batch_test_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

// A manifest text and a part of the one error it must give.
struct ManifestErrorCase {
  std::string text, expected;
};

void ExpectManifestErrors(const std::vector<ManifestErrorCase>& cases) {
  for (const ManifestErrorCase& c : cases) {
    StatusOr<std::vector<BatchTask>> tasks = ExpandManifest(c.text, "batch.json", kBatchData);
    ASSERT_FALSE(tasks.ok()) << c.text;
    EXPECT_EQ(tasks.status().code(), StatusCode::kInvalidArgument) << c.text;
    EXPECT_NE(tasks.status().message().find(c.expected), std::string::npos)
        << c.text << "\n got: " << tasks.status().message();
  }
}

TEST(Manifest, MinimalFormExpandsToTheProductInStableOrder) {
  // The issue's minimal form, as written, against real files.
  const std::string text =
      R"({"scenes": ["../analytic/lamp_box.gltf"], "goals": ["lamp_goals.json"],
          "sweep": {"objective.energy": [1e-5, 1e-4, 1e-3], "objective.clear": [0, 1]}})";
  StatusOr<std::vector<BatchTask>> tasks = ExpandManifest(text, "batch.json", kBatchData);
  ASSERT_TRUE(tasks.ok()) << tasks.status();
  ASSERT_EQ(tasks->size(), 6u);
  const double energy[] = {1e-5, 1e-5, 1e-4, 1e-4, 1e-3, 1e-3};
  const int clear[] = {0, 1, 0, 1, 0, 1};
  for (int i = 0; i < 6; ++i) {
    const BatchTask& t = (*tasks)[i];
    EXPECT_EQ(t.index, i);
    EXPECT_EQ(t.scene_path,
              fs::path(RADIOPT_TESTDATA_DIR "/analytic/lamp_box.gltf").lexically_normal().string());
    EXPECT_EQ(t.goals_path, kBatchData + "/lamp_goals.json");
    ASSERT_EQ(t.settings.size(), 2u);
    EXPECT_EQ(t.settings[0].first, "objective.energy");  // Manifest order, not alphabetical.
    EXPECT_EQ(t.settings[0].second.get<double>(), energy[i]) << i;
    EXPECT_EQ(t.settings[1].second.get<int>(), clear[i]) << i;
    EXPECT_FALSE(t.room.has_value());
  }
  // The goals each task runs with: the file with its settings applied,
  // "objective.clear" added where the file had none.
  StatusOr<std::string> goals = TaskGoalsText((*tasks)[3]);
  ASSERT_TRUE(goals.ok()) << goals.status();
  const json doc = json::parse(*goals);
  EXPECT_EQ(doc["objective"]["energy"].get<double>(), 1e-4);
  EXPECT_EQ(doc["objective"]["clear"].get<int>(), 1);
  EXPECT_EQ(doc["constraints"][0]["min"].get<double>(), 50);
}

// The minimal form exactly as written, in a folder holding room.gltf and
// goals.json (the lamp box and its goals under those names).
TEST(Manifest, MinimalFormWorksAsWrittenBesideItsFiles) {
  const std::string dir = TempDir("minimal");
  fs::copy_file(RADIOPT_TESTDATA_DIR "/analytic/lamp_box.gltf", dir + "/room.gltf");
  fs::copy_file(kBatchData + "/lamp_goals.json", dir + "/goals.json");
  std::ofstream(dir + "/batch.json")
      << R"({"scenes": ["room.gltf"], "goals": ["goals.json"], "sweep": {"objective.energy": [1e-5, 1e-4, 1e-3], "objective.clear": [0, 1]}})";
  StatusOr<std::vector<BatchTask>> tasks = PlanBatch(dir + "/batch.json");
  ASSERT_TRUE(tasks.ok()) << tasks.status();
  ASSERT_EQ(tasks->size(), 6u);
  EXPECT_EQ((*tasks)[5].scene_path, dir + "/room.gltf");
  EXPECT_EQ((*tasks)[5].goals_path, dir + "/goals.json");
  EXPECT_EQ((*tasks)[5].settings[0].second.get<double>(), 1e-3);
  EXPECT_EQ((*tasks)[5].settings[1].second.get<int>(), 1);
  fs::remove_all(dir);
}

const std::string kPhotometryData = RADIOPT_TESTDATA_DIR "/photometry";

// Products multiply after the goals and before the sweep; each task names
// its product by absolute path, and the choice survives tasks.jsonl.
TEST(Manifest, PhotometryListsAreAxesOfProducts) {
  const std::string text =
      R"({"scenes": ["../photometry/conference_room_deko.gltf"], "goals": ["../photometry/deko_goals.json"],
          "photometry": {"Downlight1,Downlight3": ["../photometry/DekoLight_acrux_565315.ldt", "../photometry/RAB_7.ies"],
                         "Downlight2": ["../photometry/LEDVANCE_BIOLUX_HCL_PL600_4058075724549.ldt"]},
          "sweep": {"objective.energy": [1e-4, 1e-3]}})";
  StatusOr<std::vector<BatchTask>> tasks = ExpandManifest(text, "batch.json", kBatchData);
  ASSERT_TRUE(tasks.ok()) << tasks.status();
  ASSERT_EQ(tasks->size(), 4u);
  const char* first[] = {"DekoLight_acrux_565315.ldt", "DekoLight_acrux_565315.ldt", "RAB_7.ies",
                         "RAB_7.ies"};
  for (int i = 0; i < 4; ++i) {
    const BatchTask& t = (*tasks)[i];
    ASSERT_EQ(t.products.size(), 2u);
    EXPECT_EQ(t.products[0].first, "Downlight1,Downlight3");
    EXPECT_EQ(t.products[0].second, kPhotometryData + "/" + first[i]) << i;
    EXPECT_EQ(t.products[1].second,
              kPhotometryData + "/LEDVANCE_BIOLUX_HCL_PL600_4058075724549.ldt");
    EXPECT_EQ(t.settings[0].second.get<double>(), i % 2 == 0 ? 1e-4 : 1e-3) << i;
  }
  const std::string dir = TempDir("products_jsonl");
  ASSERT_TRUE(WriteTasksJsonl(dir + "/tasks.jsonl", *tasks).ok());
  StatusOr<std::vector<BatchTask>> read = ReadTasksJsonl(dir + "/tasks.jsonl");
  ASSERT_TRUE(read.ok()) << read.status();
  for (size_t i = 0; i < 4; ++i)
    EXPECT_EQ(TaskToJson((*read)[i]).dump(), TaskToJson((*tasks)[i]).dump());
  EXPECT_EQ(TaskToJson((*tasks)[2])["products"]["Downlight1,Downlight3"],
            kPhotometryData + "/RAB_7.ies");
  // The committed example: three products for the three downlights.
  StatusOr<std::vector<BatchTask>> example = PlanBatch(kBatchData + "/deko_products.json");
  ASSERT_TRUE(example.ok()) << example.status();
  EXPECT_EQ(example->size(), 3u);
  fs::remove_all(dir);
}

TEST(Manifest, PhotometryErrorsNameTheManifestTheKeyAndTheLight) {
  const std::string deko =
      R"("scenes": ["../photometry/conference_room_deko.gltf"], "goals": ["../photometry/deko_goals.json"], )";
  const std::vector<ManifestErrorCase> cases = {
      {"{" + deko + R"("photometry": ["a.ies"]})", "batch.json: photometry: must be an object"},
      {"{" + deko + R"("photometry": {"Downlight*": []}})",
       "batch.json: photometry.Downlight*: must be a non-empty list"},
      {"{" + deko + R"("photometry": {"Downlight*": ["../photometry/nope.ies"]}})",
       "batch.json: photometry.Downlight*[0]: "},
      {"{" + deko + R"("photometry": {"Downlight*": ["../photometry/bad/negative_candela.ies"]}})",
       "batch.json: photometry.Downlight*[0]: "},
      {"{" + deko + R"("photometry": {"Downlight*": ["lamp_goals.json"]}})",
       "batch.json: photometry.Downlight*[0]: "},
      {"{" + deko + R"("photometry": {"Spot*": ["../photometry/RAB_7.ies"]}})",
       "batch.json: photometry.Spot*: " + kPhotometryData +
           "/conference_room_deko.gltf: 'Spot*' names no light of the scene (its photometric "
           "lights: 'Downlight1', 'Downlight2', 'Downlight3')"},
      {"{" + deko +
           R"("photometry": {"Downlight*": ["../photometry/RAB_7.ies"], "Downlight2": ["../photometry/RAB_5.ies"]}})",
       "batch.json: photometry.Downlight2: " + kPhotometryData +
           "/conference_room_deko.gltf: light 'Downlight2' is also named by 'Downlight*'"},
      {R"({"scenes": ["../default/conference_room.gltf"], "goals": ["../goals/clear.json"], "photometry": {"Spot1": ["../photometry/RAB_7.ies"]}})",
       "batch.json: photometry.Spot1: " RADIOPT_TESTDATA_DIR
       "/default/conference_room.gltf: light 'Spot1' is a spot light, not a photometric "
       "luminaire"},
      {R"({"scenes": ["../blender/office.glb"], "goals": ["lamp_goals.json"], "photometry": {"*": ["../photometry/RAB_7.ies"]}})",
       "is a binary glTF (.glb); product choice rewrites .gltf"},
  };
  ExpectManifestErrors(cases);
}

// The task's scene: a copy in the task folder where the chosen lights use
// the product (with its tilt file), the others keep theirs, and the input
// is untouched; the real glTF reader reads it.
TEST(ProductScene, TheCopyUsesTheProductAndReadsBack) {
  const std::string text =
      R"({"scenes": ["../photometry/conference_room_deko.gltf"], "goals": ["../photometry/deko_goals.json"],
          "photometry": {"Downlight1,Downlight3": ["../photometry/RAB_7_tilt_file.ies"]}})";
  StatusOr<std::vector<BatchTask>> tasks = ExpandManifest(text, "batch.json", kBatchData);
  ASSERT_TRUE(tasks.ok()) << tasks.status();
  const std::string input = kPhotometryData + "/conference_room_deko.gltf";
  const std::string before = *ReadFileToString(input);
  const std::string dir = TempDir("product_scene");
  StatusOr<std::string> written = WriteProductScene((*tasks)[0], dir);
  ASSERT_TRUE(written.ok()) << written.status();
  EXPECT_EQ(*written, dir + "/scene.gltf");
  EXPECT_EQ(*ReadFileToString(input), before);
  EXPECT_TRUE(fs::exists(dir + "/products/0/RAB_7_tilt_file.ies"));
  EXPECT_TRUE(fs::exists(dir + "/products/0/RAB_7_tilt.tlt"));
  EXPECT_TRUE(fs::exists(dir + "/DekoLight_acrux_565315.ldt"));  // Downlight2's, copied.
  StatusOr<Scene> original = ReadGltfScene(input);
  StatusOr<Scene> scene = ReadGltfScene(*written);
  ASSERT_TRUE(scene.ok()) << scene.status();
  StatusOr<PhotometricTable> rab = ReadPhotometryFile(kPhotometryData + "/RAB_7_tilt_file.ies");
  ASSERT_TRUE(rab.ok()) << rab.status();
  for (const char* name : {"Downlight1", "Downlight2", "Downlight3"}) {
    const Light& l = scene->lights[scene->FindLight(name)];
    const Light& o = original->lights[original->FindLight(name)];
    EXPECT_EQ(l.direction, o.direction) << name;
    EXPECT_EQ(l.position_m, o.position_m) << name;
    if (std::string(name) == "Downlight2") {
      EXPECT_EQ(l.photometry_file, "DekoLight_acrux_565315.ldt");
      EXPECT_EQ(l.flux_lm, o.flux_lm);
    } else {
      EXPECT_EQ(l.photometry_file, "products/0/RAB_7_tilt_file.ies") << name;
      EXPECT_NEAR(l.rated_flux_lm, l.photometry_tilt_factor * rab->flux_lm, 1e-9) << name;
      EXPECT_NEAR(l.rated_power_w, rab->input_power_w, 1e-12) << name;
    }
  }
  fs::remove_all(dir);
}

TEST(Manifest, RoomsMultiplyAndTasksRoundTripThroughJsonl) {
  StatusOr<std::vector<BatchTask>> tasks = PlanBatch(kBatchData + "/lamp_rooms.json");
  ASSERT_TRUE(tasks.ok()) << tasks.status();
  ASSERT_EQ(tasks->size(), 2u);
  ASSERT_TRUE((*tasks)[0].room.has_value());
  EXPECT_EQ((*tasks)[0].room->name, "west_half");
  EXPECT_EQ((*tasks)[0].room->box.max_m.x(), 0.0);
  EXPECT_FALSE((*tasks)[0].images);
  const std::string dir = TempDir("jsonl");
  ASSERT_TRUE(WriteTasksJsonl(dir + "/tasks.jsonl", *tasks).ok());
  StatusOr<std::vector<BatchTask>> read = ReadTasksJsonl(dir + "/tasks.jsonl");
  ASSERT_TRUE(read.ok()) << read.status();
  ASSERT_EQ(read->size(), 2u);
  for (size_t i = 0; i < 2; ++i)
    EXPECT_EQ(TaskToJson((*read)[i]).dump(), TaskToJson((*tasks)[i]).dump());
  fs::remove_all(dir);
}

TEST(Manifest, ErrorsNameTheFileAndTheKey) {
  const std::vector<ManifestErrorCase> cases = {
      {R"({"goals": ["lamp_goals.json"]})", "batch.json: scenes: is required"},
      {R"({"scenes": ["nope.gltf"], "goals": ["lamp_goals.json"]})",
       "batch.json: scenes[0]: no file"},
      {R"({"scenes": ["../analytic/lamp_box.gltf"], "goals": ["lamp_goals.json"], "swept": {}})",
       "batch.json: swept: unknown key"},
      {R"({"scenes": ["../analytic/lamp_box.gltf"], "goals": ["lamp_goals.json"], "sweep": {"objective.energy": []}})",
       "batch.json: sweep.objective.energy: must be a non-empty list"},
      {R"({"scenes": ["../analytic/lamp_box.gltf"], "goals": ["lamp_goals.json"], "sweep": {"description.x": [1]}})",
       "batch.json: sweep.description.x: "},
      {R"({"scenes": ["../analytic/lamp_box.gltf"], "goals": ["lamp_goals.json"], "sweep": {"constraints.3.min": [1]}})",
       "is a list of 1 entries"},
      // The goals reader judges the values, naming the task and the setting.
      {R"({"scenes": ["../analytic/lamp_box.gltf"], "goals": ["lamp_goals.json"], "sweep": {"objective.energy": [1e-4, "a lot"]}})",
       "batch.json: task 1: "},
      {R"({"scenes": ["../analytic/lamp_box.gltf"], "goals": ["lamp_goals.json"], "rooms": [{"name": "r", "min": [0, 0, 0], "max": [1, 0, 1]}]})",
       "batch.json: rooms[0]: min must be less than max"},
      {R"({"scenes": ["../analytic/lamp_box.gltf"], "goals": ["lamp_goals.json"], "rooms": [{"name": "east", "min": [0.1, 0, -1], "max": [1, 2, 1]}]})",
       "no surface named 'Lamp'"},
      {"[1, 2", "batch.json: not valid JSON"},
      // A number beyond double (the manifest fuzzer's find): an error, not a throw.
      {R"({"scenes": [1e400], "goals": ["lamp_goals.json"]})",
       "batch.json: not valid JSON: [json.exception.out_of_range.406] number overflow"},
  };
  ExpectManifestErrors(cases);
  EXPECT_EQ(PlanBatch(kBatchData + "/missing.json").status().code(), StatusCode::kNotFound);
}

TEST(Manifest, DottedKeysReachObjectsAndListPositions) {
  json goals = json::parse(R"({"objective": {"energy": 1}, "constraints": [{"min": 5}]})");
  ASSERT_TRUE(SetDottedKey(&goals, "objective.clear", 2).ok());
  ASSERT_TRUE(SetDottedKey(&goals, "constraints.0.min", 7).ok());
  ASSERT_TRUE(SetDottedKey(&goals, "solver.max_iterations", 3).ok());
  EXPECT_EQ(
      goals.dump(),
      R"({"objective":{"energy":1,"clear":2},"constraints":[{"min":7}],"solver":{"max_iterations":3}})");
  EXPECT_FALSE(SetDottedKey(&goals, "objective.energy.x", 1).ok());
  EXPECT_FALSE(SetDottedKey(&goals, "constraints.x", 1).ok());
}

TEST(TaskIndex, FlagThenSlurmThenKubernetesThenNone) {
  std::map<std::string, std::string> env;
  auto getenv = [&](const char* name) -> const char* {
    auto it = env.find(name);
    return it == env.end() ? nullptr : it->second.c_str();
  };
  EXPECT_FALSE(SelectTaskIndex(-1, 6, getenv)->has_value());
  env["JOB_COMPLETION_INDEX"] = "4";
  EXPECT_EQ(**SelectTaskIndex(-1, 6, getenv), 4);
  env["SLURM_ARRAY_TASK_ID"] = "2";
  EXPECT_EQ(**SelectTaskIndex(-1, 6, getenv), 2);
  EXPECT_EQ(**SelectTaskIndex(5, 6, getenv), 5);
  StatusOr<std::optional<int>> out_of_range = SelectTaskIndex(6, 6, getenv);
  ASSERT_FALSE(out_of_range.ok());
  EXPECT_NE(out_of_range.status().message().find("--task=6"), std::string::npos);
  env["SLURM_ARRAY_TASK_ID"] = "2x";
  StatusOr<std::optional<int>> bad = SelectTaskIndex(-1, 6, getenv);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("SLURM_ARRAY_TASK_ID=2x"), std::string::npos);
}

// A stand-in for radiopt_optimize: writes what the real one writes, with
// numbers from the goals, and counts its runs; exits 3 for one scene name.
std::string FakeOptimizer(const std::string& dir) {
  const std::string path = dir + "/fake_optimize.sh";
  std::ofstream(path) << R"(#!/bin/sh
for a in "$@"; do case "$a" in --out=*) out="${a#--out=}";; --goals=*) goals="${a#--goals=}";; --scene=*) scene="${a#--scene=}";; esac; done
echo run >> ")" << dir << R"(/runs.txt"
case "$scene" in *fail*) echo "bad scene" >&2; exit 3;; esac
e=$(sed -n 's/.*"energy": *\([0-9.e+-]*\).*/\1/p' "$goals" | head -n1)
flux=$(awk "BEGIN{print 1/$e}")
cat > "$out/report.json" <<JSON
{"objective": {"initial": 9, "final": 1.5, "terms": {"energy": {"initial": 1, "final": 0.5}, "impression clear": {"initial": 3, "final": $(awk "BEGIN{print 1e5*$e}")}}},
 "constraints": [{"surfaces": ["Floor"], "target": {"min": 50}, "achieved": 40, "satisfied": false}], "time_s": 0.25}
JSON
echo "{\"totals\": {\"emitted_flux_lm\": $flux}}" > "$out/solution.json"
echo '{}' > "$out/optimized.gltf"
)";
  fs::permissions(path, fs::perms::owner_all);
  return path;
}

std::vector<BatchTask> SweepTasks() {
  const std::string text =
      R"({"scenes": ["../analytic/lamp_box.gltf"], "goals": ["lamp_goals.json"],
          "sweep": {"objective.energy": [1e-4, 1e-3, 1e-2, 2e-2], "objective.clear": [1]}})";
  StatusOr<std::vector<BatchTask>> tasks = ExpandManifest(text, "batch.json", kBatchData, false);
  EXPECT_TRUE(tasks.ok()) << tasks.status();
  return *tasks;
}

int CountRuns(const std::string& dir) {
  std::ifstream in(dir + "/runs.txt");
  int n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

TEST(TaskRun, AFinishedTaskIsSkippedAndAKilledOneRunsAgain) {
  const std::string dir = TempDir("resume");
  std::vector<BatchTask> tasks = SweepTasks();
  TaskRunOptions options{FakeOptimizer(dir), 1};
  StatusOr<TaskOutcome> first = RunBatchTask(tasks[1], dir, options);
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_EQ(*first, TaskOutcome::kDone);
  EXPECT_TRUE(TaskIsDone(dir, 1));
  EXPECT_TRUE(fs::exists(TaskFolder(dir, 1) + "/log.txt"));
  EXPECT_TRUE(fs::exists(TaskFolder(dir, 1) + "/goals.json"));
  // The report says which task it is.
  const json report = json::parse(*ReadFileToString(TaskFolder(dir, 1) + "/report.json"));
  EXPECT_EQ(report["batch"]["index"], 1);
  EXPECT_EQ(report["batch"]["inputs"]["settings"]["objective.energy"].get<double>(), 1e-3);
  // A task killed half way leaves only its temporary folder.
  fs::create_directories(dir + "/tasks/.2.tmp-host-123");
  EXPECT_EQ(UnfinishedTasks(dir, 4), (std::vector<int>{0, 2, 3}));
  ASSERT_EQ(CountRuns(dir), 1);
  // Resuming on a pool of two runs exactly the unfinished ones.
  std::mutex mutex;
  std::vector<int> ran;
  Status pool = RunTaskPool(UnfinishedTasks(dir, 4), 2, [&](int i) -> Status {
    StatusOr<TaskOutcome> outcome = RunBatchTask(tasks[i], dir, options);
    if (!outcome.ok()) return outcome.status();
    std::lock_guard<std::mutex> lock(mutex);
    ran.push_back(i);
    return OkStatus();
  });
  ASSERT_TRUE(pool.ok()) << pool;
  std::sort(ran.begin(), ran.end());
  EXPECT_EQ(ran, (std::vector<int>{0, 2, 3}));
  EXPECT_EQ(CountRuns(dir), 4);
  EXPECT_FALSE(fs::exists(dir + "/tasks/.2.tmp-host-123"));
  EXPECT_TRUE(UnfinishedTasks(dir, 4).empty());
  EXPECT_EQ(*RunBatchTask(tasks[0], dir, options), TaskOutcome::kSkipped);
  EXPECT_EQ(CountRuns(dir), 4);
  fs::remove_all(dir);
}

TEST(TaskRun, ACroppedTaskPassesTheBoxAndNotesWhatIsIgnored) {
  const std::string dir = TempDir("crop");
  StatusOr<std::vector<BatchTask>> tasks = PlanBatch(kBatchData + "/lamp_rooms.json");
  ASSERT_TRUE(tasks.ok()) << tasks.status();
  const std::string fake = FakeOptimizer(dir);
  StatusOr<TaskOutcome> outcome = RunBatchTask((*tasks)[0], dir, {fake, 1});
  ASSERT_TRUE(outcome.ok()) << outcome.status();
  const std::string log = *ReadFileToString(TaskFolder(dir, 0) + "/log.txt");
  EXPECT_NE(log.find("--crop_box=-1,0,-1,0,2,1"), std::string::npos) << log;
  EXPECT_NE(log.find("--images=false"), std::string::npos) << log;
  const json report = json::parse(*ReadFileToString(TaskFolder(dir, 0) + "/report.json"));
  ASSERT_EQ(report["batch"]["notes"].size(), 1u);
  EXPECT_NE(report["batch"]["notes"][0].get<std::string>().find("light that crosses the box"),
            std::string::npos);
  fs::remove_all(dir);
}

// A product task runs radiopt_optimize on its own scene copy, says so in its
// report, and merge names the best product among the tasks that met their
// goals.
TEST(TaskRun, ProductTasksRunOnTheirSceneAndMergeNamesTheBestProduct) {
  const std::string dir = TempDir("products_run");
  StatusOr<std::vector<BatchTask>> tasks = PlanBatch(kBatchData + "/deko_products.json");
  ASSERT_TRUE(tasks.ok()) << tasks.status();
  ASSERT_EQ(tasks->size(), 3u);
  const TaskRunOptions options{FakeOptimizer(dir), 1};
  for (const BatchTask& t : *tasks) ASSERT_EQ(*RunBatchTask(t, dir, options), TaskOutcome::kDone);
  const std::string log = *ReadFileToString(TaskFolder(dir, 1) + "/log.txt");
  EXPECT_NE(log.find("/scene.gltf --goals="), std::string::npos) << log;
  StatusOr<Scene> scene = ReadGltfScene(TaskFolder(dir, 1) + "/scene.gltf");
  ASSERT_TRUE(scene.ok()) << scene.status();
  EXPECT_EQ(scene->lights[scene->FindLight("Downlight3")].photometry_file, "products/0/RAB_7.ies");
  const json report = json::parse(*ReadFileToString(TaskFolder(dir, 1) + "/report.json"));
  ASSERT_EQ(report["batch"]["notes"].size(), 1u);
  EXPECT_NE(report["batch"]["notes"][0].get<std::string>().find("product: the lights "
                                                                "'Downlight*' use " +
                                                                kPhotometryData + "/RAB_7.ies"),
            std::string::npos)
      << report["batch"].dump();
  // The fake's designs miss their goal: no best product yet.
  StatusOr<json> summary = MergeBatch(dir, *tasks);
  ASSERT_TRUE(summary.ok()) << summary.status();
  ASSERT_EQ((*summary)["products"].size(), 1u);
  EXPECT_TRUE((*summary)["products"][0]["best"].is_null());
  EXPECT_EQ((*summary)["products"][0]["lowest_objective"]["index"], 0);  // All 1.5: the first.
  // Tasks 1 and 2 meet it, task 2 at the lower objective, task 0 lower still
  // but missing it: product 2 is best.
  const double objectives[] = {0.5, 3.0, 2.0};
  for (int i = 0; i < 3; ++i) {
    json r = json::parse(*ReadFileToString(TaskFolder(dir, i) + "/report.json"));
    r["objective"]["final"] = objectives[i];
    r["constraints"][0]["satisfied"] = i > 0;
    ASSERT_TRUE(WriteFileAtomically(TaskFolder(dir, i) + "/report.json", r.dump()).ok());
  }
  summary = MergeBatch(dir, *tasks);
  ASSERT_TRUE(summary.ok()) << summary.status();
  const json& axis = (*summary)["products"][0];
  EXPECT_EQ(axis["selector"], "Downlight*");
  ASSERT_EQ(axis["products"].size(), 3u);
  EXPECT_EQ(axis["products"][0]["goals_met"], 0);
  EXPECT_TRUE(axis["products"][0]["best_index"].is_null());
  EXPECT_EQ(axis["products"][1]["best_index"], 1);
  EXPECT_EQ(axis["best"]["index"], 2);
  EXPECT_EQ(axis["best"]["file"], (*tasks)[2].products[0].second);
  EXPECT_EQ(axis["best"]["objective"].get<double>(), 2.0);
  EXPECT_EQ(axis["lowest_objective"]["index"], 0);  // Lower, but its goal failed.
  EXPECT_EQ(axis["products"][0]["lowest_objective"].get<double>(), 0.5);
  const std::string csv = SummaryCsv(*summary);
  EXPECT_EQ(
      csv.substr(0, csv.find('\n')).find("index,status,scene,goals,room,photometry Downlight*,"),
      0u)
      << csv;
  EXPECT_NE(csv.find(",RAB_7.ies,"), std::string::npos) << csv;
  fs::remove_all(dir);
}

TEST(Pareto, KeepsExactlyTheNonDominatedPoints) {
  const std::vector<ParetoPoint> points = {{0, 1, 5}, {1, 2, 3}, {2, 3, 4},   {3, 4, 1},
                                           {4, 2, 3}, {5, 5, 1}, {6, NAN, 0}, {7, 0.5, 9}};
  const std::vector<ParetoPoint> front = ParetoFront(points);
  std::vector<int> indices;
  for (const ParetoPoint& p : front) indices.push_back(p.index);
  // 2 is dominated by 1; 5 by 3; 4 equals 1 and is kept; 6 is not finite.
  EXPECT_EQ(indices, (std::vector<int>{7, 0, 1, 4, 3}));
}

TEST(Merge, ListsDoneFailedAndMissingTasksAndTheFront) {
  const std::string dir = TempDir("merge");
  std::vector<BatchTask> tasks = SweepTasks();
  tasks[2].scene_path = dir + "/fail.gltf";  // The fake optimizer fails on it.
  TaskRunOptions options{FakeOptimizer(dir), 1};
  ASSERT_EQ(*RunBatchTask(tasks[0], dir, options), TaskOutcome::kDone);
  ASSERT_EQ(*RunBatchTask(tasks[1], dir, options), TaskOutcome::kDone);
  ASSERT_EQ(*RunBatchTask(tasks[2], dir, options), TaskOutcome::kFailed);
  EXPECT_FALSE(TaskIsDone(dir, 2));  // A failed task is run again on resume.
  StatusOr<json> summary = MergeBatch(dir, tasks);
  ASSERT_TRUE(summary.ok()) << summary.status();
  const json& s = *summary;
  EXPECT_EQ(s["counts"]["done"], 2);
  EXPECT_EQ(s["counts"]["failed"], 1);
  EXPECT_EQ(s["counts"]["missing"], 1);
  EXPECT_EQ(s["failed"], json::parse("[2]"));
  EXPECT_EQ(s["missing"], json::parse("[3]"));
  const json& t0 = s["tasks"][0];
  EXPECT_EQ(t0["status"], "done");
  EXPECT_EQ(t0["objective"].get<double>(), 1.5);
  EXPECT_EQ(t0["goals_met"], false);
  EXPECT_NEAR(t0["worst_goal_violation"].get<double>(), 0.2, 1e-12);  // (50 - 40) / 50.
  EXPECT_NEAR(t0["emitted_flux_lm"].get<double>(), 1e4, 1e-6);
  EXPECT_EQ(t0["optimize_time_s"].get<double>(), 0.25);
  EXPECT_NE(s["tasks"][2]["error"].get<std::string>().find("code 3"), std::string::npos);
  // Front of energy against clarity: task 0 emits 1e4 lm with clear 10 (unweighted
  // 10 / 1), task 1 1e3 lm with clear 100: neither dominates.
  ASSERT_EQ(s["pareto"].size(), 2u);
  EXPECT_EQ(s["pareto"][0]["criterion"], "impression clear");
  EXPECT_EQ(s["pareto"][0]["points"].size(), 2u);
  EXPECT_EQ(s["pareto"][1]["criterion"], "worst_goal_violation");
  // Equal violations: the brighter design is dominated.
  ASSERT_EQ(s["pareto"][1]["points"].size(), 1u);
  EXPECT_EQ(s["pareto"][1]["points"][0]["index"], 1);
  const std::string csv = SummaryCsv(s);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "index,status,scene,goals,room,objective.energy,objective.clear,objective,goals_met,"
            "worst_goal_violation,emitted_flux_lm,time_s,term energy,term impression clear");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);
  EXPECT_NE(csv.find("\n3,missing,"), std::string::npos) << csv;
  EXPECT_NE(ParetoGnuplotScript(s, "p.dat", "p.png").find("set output 'p.png'"), std::string::npos);
  fs::remove_all(dir);
}

TEST(ClusterScripts, SlurmArrayAndIndexedJobCarryTheCounts) {
  ClusterJobOptions o;
  o.batch_dir = "/shared/batch";
  o.batch_program = "/opt/radiopt/bin/radiopt_batch";
  o.task_count = 12;
  o.max_parallel = 4;
  o.cpus_per_task = 2;
  const std::string sbatch = SlurmBatchScript(o);
  EXPECT_NE(sbatch.find("#SBATCH --array=0-11%4\n"), std::string::npos) << sbatch;
  EXPECT_NE(sbatch.find("#SBATCH --cpus-per-task=2\n"), std::string::npos);
  EXPECT_NE(sbatch.find("#SBATCH --output=/shared/batch/logs/slurm-%A_%a.out\n"),
            std::string::npos);
  EXPECT_NE(sbatch.find("'/opt/radiopt/bin/radiopt_batch' run --out='/shared/batch'"),
            std::string::npos);
  const std::string yaml = KubernetesIndexedJob(o);
  EXPECT_NE(yaml.find("completionMode: Indexed\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("completions: 12\n"), std::string::npos);
  EXPECT_NE(yaml.find("parallelism: 4\n"), std::string::npos);
}

}  // namespace
}  // namespace radiopt
