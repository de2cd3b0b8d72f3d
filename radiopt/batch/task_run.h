// Running batch tasks (batch/): one task per process or a bounded local
// pool, each into its own folder, resumable.
//
// Layout under the batch folder DIR:
//   DIR/tasks.jsonl            the plan (manifest.h)
//   DIR/tasks/N/               a finished task: task.json ({"index", "status":
//                              "done", "inputs", "exit_code", "time_s"}),
//                              goals.json (the goals the task ran with),
//                              report.json (with a "batch" section: index,
//                              inputs, notes), solution.json, optimized.gltf,
//                              log.txt, and the pictures when images are on
//   DIR/tasks/N.failed/        the last failed attempt (task.json with
//                              "status": "failed", log.txt)
//   DIR/tasks/.N.tmp-HOST-PID/ an attempt under way
// A task is written into its temporary folder and renamed to DIR/tasks/N
// only when everything is there, so DIR/tasks/N is complete or absent; a
// killed task leaves only its temporary folder, which the next attempt of
// that task removes. A task with DIR/tasks/N is skipped: resubmitting a
// batch runs what is missing or failed.
//
// Each task runs the radiopt_optimize program (the same binary as a user's
// single run, so a batch's results are those of radiopt_optimize), with
//   --scene=S --goals=DIR/tasks/.N.tmp/goals.json --out=DIR/tasks/.N.tmp
//   --quiet --threads=T [--max_iterations=M] [--images=false] [--crop_box=...]
//
// Thread safety: RunBatchTask may run concurrently for different tasks.
#ifndef RADIOPT_BATCH_TASK_RUN_H_
#define RADIOPT_BATCH_TASK_RUN_H_

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/batch/manifest.h"

namespace radiopt {

// Where a task's index comes from: an explicit --task (>= 0, or -1 for
// none), else SLURM_ARRAY_TASK_ID, else JOB_COMPLETION_INDEX (Kubernetes
// indexed jobs), read through `getenv`. nullopt = no index (run every
// unfinished task). InvalidArgument naming the flag or variable for a
// value that is not an integer in 0 .. task_count-1.
StatusOr<std::optional<int>> SelectTaskIndex(int task_flag, int task_count,
                                             const std::function<const char*(const char*)>& getenv);

std::string TaskFolder(const std::string& batch_dir, int index);        // DIR/tasks/N
std::string FailedTaskFolder(const std::string& batch_dir, int index);  // DIR/tasks/N.failed
// True when DIR/tasks/N/task.json says "done".
bool TaskIsDone(const std::string& batch_dir, int index);
// The indices of `task_count` tasks without a finished folder, ascending.
std::vector<int> UnfinishedTasks(const std::string& batch_dir, int task_count);

struct TaskRunOptions {
  std::string optimizer_path;  // The radiopt_optimize binary.
  int threads = 1;             // Its --threads.
};

enum class TaskOutcome { kDone, kSkipped, kFailed };
const char* ToString(TaskOutcome outcome);

// Runs one task as above. kFailed (with DIR/tasks/N.failed written) when
// radiopt_optimize fails; an error Status only when the batch folder itself
// cannot be written.
StatusOr<TaskOutcome> RunBatchTask(const BatchTask& task, const std::string& batch_dir,
                                   const TaskRunOptions& options);

// Runs `run(index)` for every index in `indices` on at most `workers`
// threads at once (each call a whole task), in index order of starting.
// Returns the first error Status a call returned, after all have finished.
Status RunTaskPool(const std::vector<int>& indices, int workers,
                   const std::function<Status(int)>& run);

// Runs `argv` (argv[0] a path) with stdout and stderr appended to
// `log_path`, stdin from /dev/null; returns its exit code, or 128 + signal
// when it was killed. Unavailable when it cannot be started.
StatusOr<int> RunProgram(const std::vector<std::string>& argv, const std::string& log_path);

}  // namespace radiopt

#endif  // RADIOPT_BATCH_TASK_RUN_H_
