#include "radiopt/batch/task_run.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <thread>

#include "radiopt/base/file_util.h"
#include "radiopt/base/json_parse.h"
#include "radiopt/base/timing.h"
#include "radiopt/batch/product_scene.h"

extern char** environ;

namespace radiopt {
namespace {

using json = nlohmann::ordered_json;
namespace fs = std::filesystem;

// The note every cropped task's report carries (DIALux says the same of its
// room-by-room calculation).
constexpr char kCropNote[] =
    "cropped to a room: only the surfaces and lights inside the box were lit; light that "
    "crosses the box (through doors and openings, from lamps next door) is ignored";

std::optional<long long> ParseInteger(const std::string& text) {
  if (text.empty() || text.size() > 12) return std::nullopt;
  size_t used = 0;
  try {
    const long long value = std::stoll(text, &used);
    if (used != text.size()) return std::nullopt;
    return value;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

std::string HostName() {
  char name[256] = {0};
  if (gethostname(name, sizeof name - 1) != 0) return "host";
  return name;
}

Status WriteJson(const std::string& path, const json& j) {
  return WriteFileAtomically(path, j.dump(2) + "\n");
}

// Removes earlier attempts of task `index` that were killed (.N.tmp-*).
void RemoveStaleAttempts(const std::string& batch_dir, int index) {
  const std::string prefix = "." + std::to_string(index) + ".tmp-";
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(batch_dir + "/tasks", ec))
    if (entry.path().filename().string().rfind(prefix, 0) == 0) fs::remove_all(entry.path(), ec);
}

}  // namespace

const char* ToString(TaskOutcome outcome) {
  switch (outcome) {
    case TaskOutcome::kDone:
      return "done";
    case TaskOutcome::kSkipped:
      return "skipped (already done)";
    case TaskOutcome::kFailed:
      return "failed";
  }
  return "?";
}

StatusOr<std::optional<int>> SelectTaskIndex(
    int task_flag, int task_count, const std::function<const char*(const char*)>& getenv) {
  std::string source, text;
  if (task_flag >= 0) {
    source = "--task";
    text = std::to_string(task_flag);
  } else {
    for (const char* name : {"SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX"}) {
      const char* value = getenv(name);
      if (value != nullptr && *value != '\0') {
        source = name;
        text = value;
        break;
      }
    }
  }
  if (source.empty()) return std::optional<int>();
  const std::optional<long long> value = ParseInteger(text);
  if (!value || *value < 0 || *value >= task_count)
    return InvalidArgumentError(source + "=" + text + ": must be a task index in 0.." +
                                std::to_string(task_count - 1) + " (tasks.jsonl has " +
                                std::to_string(task_count) + " tasks)");
  return std::optional<int>(static_cast<int>(*value));
}

std::string TaskFolder(const std::string& batch_dir, int index) {
  return batch_dir + "/tasks/" + std::to_string(index);
}

std::string FailedTaskFolder(const std::string& batch_dir, int index) {
  return TaskFolder(batch_dir, index) + ".failed";
}

bool TaskIsDone(const std::string& batch_dir, int index) {
  StatusOr<std::string> text = ReadFileToString(TaskFolder(batch_dir, index) + "/task.json");
  if (!text.ok()) return false;
  const StatusOr<json> j = ParseJson<json>(*text, "");
  return j.ok() && j->is_object() && j->value("status", "") == "done";
}

std::vector<int> UnfinishedTasks(const std::string& batch_dir, int task_count) {
  std::vector<int> unfinished;
  for (int i = 0; i < task_count; ++i)
    if (!TaskIsDone(batch_dir, i)) unfinished.push_back(i);
  return unfinished;
}

StatusOr<int> RunProgram(const std::vector<std::string>& argv, const std::string& log_path) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND,
                                   0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, argv[0].c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0)
    return Status(StatusCode::kUnavailable,
                  "cannot start " + argv[0] + ": " + std::strerror(spawned));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR)
      return Status(StatusCode::kUnavailable,
                    "waiting for " + argv[0] + ": " + std::strerror(errno));
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 255;
}

StatusOr<TaskOutcome> RunBatchTask(const BatchTask& task, const std::string& batch_dir,
                                   const TaskRunOptions& options) {
  if (TaskIsDone(batch_dir, task.index)) return TaskOutcome::kSkipped;
  const auto start = std::chrono::steady_clock::now();
  Status made = MakeDirectories(batch_dir + "/tasks");
  if (!made.ok()) return made;
  RemoveStaleAttempts(batch_dir, task.index);
  const std::string attempt =
      batch_dir + "/tasks/." + std::to_string(task.index) + ".tmp-" + HostName() + "-" +
      std::to_string(getpid()) + "-" +
      std::to_string(std::hash<std::thread::id>()(std::this_thread::get_id()) % 100000);
  made = MakeDirectories(attempt);
  if (!made.ok()) return made;
  const std::string log = attempt + "/log.txt";

  std::vector<std::string> notes;
  int exit_code = 0;
  StatusOr<std::string> goals_text = TaskGoalsText(task);
  Status written = goals_text.ok() ? WriteFileAtomically(attempt + "/goals.json", *goals_text)
                                   : goals_text.status();
  // With products, the task runs on its own copy of the scene.
  std::string scene_path = task.scene_path;
  if (written.ok() && !task.products.empty()) {
    StatusOr<std::string> product_scene = WriteProductScene(task, attempt);
    if (product_scene.ok()) {
      scene_path = *product_scene;
      for (const auto& [selector, file] : task.products)
        notes.push_back("product: the lights '" + selector + "' use " + file +
                        " (scene.gltf is the task's scene with that photometry)");
    } else {
      written = product_scene.status();
    }
  }
  std::string setup_error;
  if (!written.ok()) {
    setup_error = written.message();
    WriteFileAtomically(log, "radiopt_batch: " + setup_error + "\n").IgnoreError();
    exit_code = -1;
  } else {
    std::vector<std::string> argv = {options.optimizer_path,
                                     "--scene=" + scene_path,
                                     "--goals=" + attempt + "/goals.json",
                                     "--out=" + attempt,
                                     "--quiet",
                                     "--threads=" + std::to_string(options.threads)};
    if (task.max_iterations >= 0)
      argv.push_back("--max_iterations=" + std::to_string(task.max_iterations));
    if (!task.images) argv.push_back("--images=false");
    if (task.room) {
      const Vec3& lo = task.room->box.min_m;
      const Vec3& hi = task.room->box.max_m;
      char box[256];
      std::snprintf(box, sizeof box, "--crop_box=%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", lo.x(),
                    lo.y(), lo.z(), hi.x(), hi.y(), hi.z());
      argv.push_back(box);
      notes.push_back(std::string(kCropNote) + " (room '" + task.room->name + "', " +
                      ToString(task.room->box) + ")");
    }
    std::string command_line;
    for (const std::string& a : argv) command_line += (command_line.empty() ? "" : " ") + a;
    WriteFileAtomically(
        log, "radiopt_batch: task " + std::to_string(task.index) + ": " + command_line + "\n")
        .IgnoreError();
    StatusOr<int> ran = RunProgram(argv, log);
    if (!ran.ok()) return ran.status();
    exit_code = *ran;
  }
  const double time_s = SecondsSince(start);

  json record;
  record["index"] = task.index;
  record["status"] = exit_code == 0 ? "done" : "failed";
  record["inputs"] = TaskToJson(task);
  record["exit_code"] = exit_code;
  record["time_s"] = time_s;
  record["host"] = HostName();
  if (!setup_error.empty()) record["error"] = setup_error;
  if (exit_code == 0) {
    // The report says which task it belongs to and what the batch changed.
    StatusOr<std::string> report_text = ReadFileToString(attempt + "/report.json");
    StatusOr<json> parsed = report_text.ok() ? ParseJson<json>(*report_text, "") : json();
    json report = parsed.ok() ? std::move(parsed).value() : json();
    if (!report.is_object()) {
      record["status"] = "failed";
      record["error"] = "radiopt_optimize exited 0 but wrote no readable report.json";
    } else {
      report["batch"] = {{"index", task.index}, {"inputs", TaskToJson(task)}, {"notes", notes}};
      written = WriteJson(attempt + "/report.json", report);
      if (!written.ok()) return written;
    }
  }
  const bool done = record["status"] == "done";
  written = WriteJson(attempt + "/task.json", record);
  if (!written.ok()) return written;
  const std::string final_dir =
      done ? TaskFolder(batch_dir, task.index) : FailedTaskFolder(batch_dir, task.index);
  std::error_code ec;
  if (!done) fs::remove_all(final_dir, ec);
  fs::remove_all(FailedTaskFolder(batch_dir, task.index), ec);
  fs::rename(attempt, final_dir, ec);
  if (ec) {
    // Another attempt of the same task finished first: its folder stays.
    fs::remove_all(attempt, ec);
    if (done && TaskIsDone(batch_dir, task.index)) return TaskOutcome::kSkipped;
    return Status(StatusCode::kUnavailable, "cannot rename " + attempt + " to " + final_dir);
  }
  return done ? TaskOutcome::kDone : TaskOutcome::kFailed;
}

Status RunTaskPool(const std::vector<int>& indices, int workers,
                   const std::function<Status(int)>& run) {
  std::atomic<size_t> next{0};
  std::mutex mutex;
  Status first_error;
  auto worker = [&] {
    for (size_t i = next++; i < indices.size(); i = next++) {
      Status s = run(indices[i]);
      std::lock_guard<std::mutex> lock(mutex);
      if (!s.ok() && first_error.ok()) first_error = s;
    }
  };
  const int count = std::max(1, std::min<int>(workers, static_cast<int>(indices.size())));
  std::vector<std::thread> threads;
  for (int t = 1; t < count; ++t) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  return first_error;
}

}  // namespace radiopt
