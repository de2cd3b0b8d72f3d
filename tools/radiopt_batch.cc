// radiopt_batch: many optimisations (rooms of a building, design sweeps) as
// one batch that runs on this machine, as a Slurm job array or as a
// Kubernetes indexed job. radiopt schedules nothing: each task is one
// radiopt_optimize run into DIR/tasks/N/ (batch/task_run.h), and the
// scheduler decides where and when.
//
//   radiopt_batch plan  --manifest=batch.json --out=DIR   # DIR/tasks.jsonl
//   radiopt_batch run   --out=DIR [--task=N]              # one task, or every unfinished one
//   radiopt_batch merge --out=DIR                         # summary.json, summary.csv, pareto.png
//   radiopt_batch slurm --out=DIR [--max_parallel=K]      # DIR/radiopt_batch.sbatch
//   radiopt_batch k8s   --out=DIR [--image=IMAGE]         # DIR/radiopt_batch.k8s.yaml
//
// Exit codes: 0 done; 1 bad manifest or plan, a failed task or a failed
// write; 2 bad flags or sub-command.
#include <gflags/gflags.h>
#include <glog/logging.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <string>

#include "radiopt/base/file_util.h"
#include "radiopt/base/parallel.h"
#include "radiopt/batch/cluster_scripts.h"
#include "radiopt/batch/manifest.h"
#include "radiopt/batch/merge.h"
#include "radiopt/batch/task_run.h"
#include "tools/flag_syntax.h"
#include "tools/tool_help.h"

DEFINE_string(manifest, "", "plan: the batch manifest (batch.json; README \"Batches\").");
DEFINE_string(out, "out/batch",
              "The batch folder (tasks.jsonl, tasks/N/, summary.json, job scripts).");
DEFINE_int32(task, -1,
             "run: the task index; -1 = SLURM_ARRAY_TASK_ID, else JOB_COMPLETION_INDEX, else every "
             "unfinished task on this machine.");
DEFINE_int32(jobs, 0,
             "run without an index: tasks at once on this machine; 0 = hardware threads; 0..1024.");
DEFINE_int32(threads, 0,
             "run: radiopt_optimize --threads per task; 0 = SLURM_CPUS_PER_TASK if set, else "
             "hardware threads / --jobs; 0..1024.");
DEFINE_string(
    optimizer, "",
    "run, slurm, k8s: the radiopt_optimize program; empty = the one beside radiopt_batch.");
DEFINE_int32(max_parallel, 0,
             "slurm, k8s: tasks at once (Slurm's %K, the Job's parallelism); 0 = all.");
DEFINE_int32(cpus_per_task, 1, "slurm, k8s: CPUs (threads) per task; 1..1024.");
DEFINE_string(image, "radiopt:latest", "k8s: a container image with radiopt installed.");
DEFINE_string(volume_claim, "",
              "k8s: PersistentVolumeClaim that holds the batch folder; empty = a hostPath volume.");
DEFINE_bool(plot, true, "merge: draw DIR/pareto.png with gnuplot when it is installed.");

namespace fs = std::filesystem;

const radiopt_tools::ToolHelp kHelp{
    "radiopt_batch",
    "runs many optimisations (rooms, sweeps) locally, as a Slurm array or a Kubernetes indexed "
    "job.",
    "radiopt_batch plan|run|merge|slurm|k8s --out=DIR [flags]",
    {{"Plan", {"manifest", "out"}},
     {"Run", {"task", "jobs", "threads", "optimizer"}},
     {"Merge", {"plot"}},
     {"Cluster scripts", {"max_parallel", "cpus_per_task", "image", "volume_claim"}}},
    {"radiopt_batch plan --manifest=testdata/batch/default_room_sweep.json --out=out/sweep",
     "radiopt_batch run --out=out/sweep --jobs=2", "radiopt_batch merge --out=out/sweep",
     "radiopt_batch slurm --out=out/sweep --max_parallel=8 && sbatch --wait "
     "out/sweep/radiopt_batch.sbatch"}};

namespace {

std::string SelfDirectory() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : self.parent_path().string();
}

int Plan(const std::string& dir) {
  if (FLAGS_manifest.empty()) {
    std::cerr << "radiopt_batch plan: --manifest is required\n";
    return 2;
  }
  radiopt::StatusOr<std::vector<radiopt::BatchTask>> tasks = radiopt::PlanBatch(FLAGS_manifest);
  if (!tasks.ok()) {
    std::cerr << tasks.status().message() << "\n";
    return 1;
  }
  radiopt::Status written = radiopt::MakeDirectories(dir);
  if (written.ok()) written = radiopt::WriteTasksJsonl(dir + "/tasks.jsonl", *tasks);
  if (!written.ok()) {
    std::cerr << "radiopt_batch plan: " << written << "\n";
    return 1;
  }
  std::cout << "wrote " << dir << "/tasks.jsonl: " << tasks->size() << " tasks\n";
  return 0;
}

int Run(const std::string& dir, const std::vector<radiopt::BatchTask>& tasks) {
  radiopt::StatusOr<std::optional<int>> index =
      radiopt::SelectTaskIndex(FLAGS_task, static_cast<int>(tasks.size()),
                               [](const char* name) { return std::getenv(name); });
  if (!index.ok()) {
    std::cerr << "radiopt_batch run: " << index.status().message() << "\n";
    return 2;
  }
  const std::vector<int> todo = index->has_value()
                                    ? std::vector<int>{**index}
                                    : radiopt::UnfinishedTasks(dir, static_cast<int>(tasks.size()));
  const int jobs = index->has_value() ? 1
                   : FLAGS_jobs > 0   ? FLAGS_jobs
                                      : std::min<int>(radiopt::HardwareThreads(),
                                                    std::max<size_t>(1, todo.size()));
  radiopt::TaskRunOptions options;
  options.optimizer_path =
      FLAGS_optimizer.empty() ? SelfDirectory() + "/radiopt_optimize" : FLAGS_optimizer;
  const char* slurm_cpus = std::getenv("SLURM_CPUS_PER_TASK");
  options.threads = FLAGS_threads > 0 ? FLAGS_threads
                    : slurm_cpus != nullptr && std::atoi(slurm_cpus) > 0
                        ? std::atoi(slurm_cpus)
                        : std::max(1, radiopt::HardwareThreads() / jobs);
  std::mutex print;
  int failed = 0;
  const radiopt::Status status = radiopt::RunTaskPool(todo, jobs, [&](int i) -> radiopt::Status {
    radiopt::StatusOr<radiopt::TaskOutcome> outcome = radiopt::RunBatchTask(tasks[i], dir, options);
    if (!outcome.ok()) return outcome.status();
    std::lock_guard<std::mutex> lock(print);
    if (*outcome == radiopt::TaskOutcome::kFailed) {
      ++failed;
      std::cerr << "radiopt_batch: task " << i << " failed; see "
                << radiopt::FailedTaskFolder(dir, i) << "/log.txt\n";
    }
    std::cout << "task " << i << ": " << radiopt::ToString(*outcome) << "\n";
    return radiopt::OkStatus();
  });
  if (!status.ok()) {
    std::cerr << "radiopt_batch run: " << status << "\n";
    return 1;
  }
  return failed > 0 ? 1 : 0;
}

int Merge(const std::string& dir, const std::vector<radiopt::BatchTask>& tasks) {
  radiopt::StatusOr<nlohmann::ordered_json> summary = radiopt::MergeBatch(dir, tasks);
  if (!summary.ok()) {
    std::cerr << "radiopt_batch merge: " << summary.status() << "\n";
    return 1;
  }
  radiopt::Status written =
      radiopt::WriteFileAtomically(dir + "/summary.json", summary->dump(2) + "\n");
  if (written.ok())
    written = radiopt::WriteFileAtomically(dir + "/summary.csv", radiopt::SummaryCsv(*summary));
  const std::string gp =
      radiopt::ParetoGnuplotScript(*summary, dir + "/pareto.dat", dir + "/pareto.png");
  if (written.ok() && !gp.empty()) {
    written = radiopt::WriteFileAtomically(dir + "/pareto.dat", radiopt::ParetoData(*summary));
    if (written.ok()) written = radiopt::WriteFileAtomically(dir + "/pareto.gp", gp);
  }
  if (!written.ok()) {
    std::cerr << "radiopt_batch merge: " << written << "\n";
    return 1;
  }
  const auto& counts = (*summary)["counts"];
  std::cout << "wrote " << dir << "/summary.json, summary.csv: " << counts["done"] << " done, "
            << counts["failed"] << " failed, " << counts["missing"] << " missing of "
            << counts["tasks"] << "\n";
  for (const auto& axis : (*summary)["products"]) {
    const auto& best = axis["best"];
    std::cout << "photometry '" << axis["selector"].get<std::string>() << "': best product "
              << (best.is_null()
                      ? std::string("none (no task met its goals)")
                      : best["file"].get<std::string>() + " (task " + best["index"].dump() +
                            ", objective " + best["objective"].dump() + ")");
    const auto& lowest = axis["lowest_objective"];
    if (best.is_null() && !lowest.is_null())
      std::cout << "; lowest objective " << lowest["objective"].dump() << " with "
                << lowest["file"].get<std::string>() << " (task " << lowest["index"].dump()
                << ", goals not met)";
    std::cout << "\n";
  }
  if (!gp.empty() && FLAGS_plot) {
    if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
      std::cout << "gnuplot not found: no pareto.png (pareto.gp and pareto.dat are written)\n";
    } else if (std::system(
                   ("gnuplot '" + dir + "/pareto.gp' 2>'" + dir + "/pareto.log'").c_str()) != 0) {
      std::cerr << "radiopt_batch merge: gnuplot failed on " << dir
                << "/pareto.gp (see pareto.log)\n";
      return 1;
    } else {
      std::cout << "wrote " << dir << "/pareto.png\n";
    }
  }
  return 0;
}

int WriteJobScript(const std::string& command, const std::string& dir, size_t task_count) {
  if (FLAGS_max_parallel < 0 || FLAGS_cpus_per_task < 1 || FLAGS_cpus_per_task > 1024) {
    std::cerr << "radiopt_batch " << command
              << ": --max_parallel must be >= 0 and --cpus_per_task in 1..1024\n";
    return 2;
  }
  radiopt::ClusterJobOptions options;
  options.batch_dir = fs::absolute(dir).lexically_normal().string();
  options.batch_program = SelfDirectory() + "/radiopt_batch";
  options.task_count = static_cast<int>(task_count);
  options.max_parallel = FLAGS_max_parallel;
  options.cpus_per_task = FLAGS_cpus_per_task;
  options.image = FLAGS_image;
  options.volume_claim = FLAGS_volume_claim;
  // Tasks run in the batch folder (Slurm's --chdir) or another machine's.
  if (FLAGS_optimizer.find('/') != std::string::npos)
    options.optimizer_path = fs::absolute(FLAGS_optimizer).lexically_normal().string();
  const bool slurm = command == "slurm";
  if (!slurm) options.batch_program = "radiopt_batch";  // On the image's PATH.
  const std::string path = dir + (slurm ? "/radiopt_batch.sbatch" : "/radiopt_batch.k8s.yaml");
  radiopt::Status written = radiopt::MakeDirectories(dir + "/logs");
  if (written.ok())
    written = radiopt::WriteFileAtomically(
        path, slurm ? radiopt::SlurmBatchScript(options) : radiopt::KubernetesIndexedJob(options));
  if (!written.ok()) {
    std::cerr << "radiopt_batch " << command << ": " << written << "\n";
    return 1;
  }
  std::cout << "wrote " << path << " (" << task_count << " tasks)\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  gflags::SetUsageMessage("radiopt_batch plan|run|merge|slurm|k8s --out=DIR [flags]");
  if (radiopt_tools::PrintHelpIfAsked(kHelp, __FILE__, argc, argv)) return 0;
  if (!radiopt_tools::CheckFlagSyntax("radiopt_batch", argc, argv)) return 2;
  gflags::ParseCommandLineFlags(&argc, &argv, /*remove_flags=*/true);
  const std::string command = argc > 1 ? argv[1] : "";
  if (argc != 2 || (command != "plan" && command != "run" && command != "merge" &&
                    command != "slurm" && command != "k8s")) {
    std::cerr
        << "radiopt_batch: expected one sub-command, plan, run, merge, slurm or k8s (--help)\n";
    return 2;
  }
  if (FLAGS_out.empty()) {
    std::cerr << "radiopt_batch: --out must not be empty\n";
    return 2;
  }
  if (FLAGS_jobs < 0 || FLAGS_jobs > 1024 || FLAGS_threads < 0 || FLAGS_threads > 1024) {
    std::cerr << "radiopt_batch: --jobs and --threads must be in 0..1024\n";
    return 2;
  }
  const std::string dir = FLAGS_out;
  if (command == "plan") return Plan(dir);
  radiopt::StatusOr<std::vector<radiopt::BatchTask>> tasks =
      radiopt::ReadTasksJsonl(dir + "/tasks.jsonl");
  if (!tasks.ok()) {
    std::cerr << "radiopt_batch " << command << ": " << tasks.status().message() << "\n";
    return 1;
  }
  if (command == "run") return Run(dir, *tasks);
  if (command == "merge") return Merge(dir, *tasks);
  return WriteJobScript(command, dir, tasks->size());
}
