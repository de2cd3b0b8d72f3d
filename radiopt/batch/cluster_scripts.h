// Job scripts for the schedulers that run a batch (batch/): radiopt does not
// schedule; Slurm and Kubernetes do, one array task / pod per batch task,
// each calling `radiopt_batch run --out=DIR`, which reads its index from
// SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX (task_run.h).
//
// Thread safety: pure functions.
#ifndef RADIOPT_BATCH_CLUSTER_SCRIPTS_H_
#define RADIOPT_BATCH_CLUSTER_SCRIPTS_H_

#include <string>

namespace radiopt {

struct ClusterJobOptions {
  std::string batch_dir;       // Absolute: every node must see it (shared file system).
  std::string batch_program;   // The radiopt_batch to call (absolute path or on PATH).
  std::string optimizer_path;  // Passed as run --optimizer when not empty.
  int task_count = 0;          // N: indices 0 .. N-1.
  int max_parallel = 0;        // K: tasks at once; 0 = no limit (Slurm), N (Kubernetes).
  int cpus_per_task = 1;       // Threads of each task.
  std::string job_name = "radiopt_batch";
  std::string image = "radiopt:latest";  // Kubernetes: an image with radiopt installed.
  std::string volume_claim;  // Kubernetes: PersistentVolumeClaim holding batch_dir; "" = hostPath.
};

// An sbatch script: #SBATCH --array=0-(N-1)%K, --cpus-per-task=C, one log
// per task (DIR/logs/slurm-<job>_<task>.out), and `radiopt_batch run`.
std::string SlurmBatchScript(const ClusterJobOptions& options);

// A Kubernetes Indexed Job (batch/v1, completionMode: Indexed,
// completions: N, parallelism: K), the batch folder mounted at the same
// path in every pod.
std::string KubernetesIndexedJob(const ClusterJobOptions& options);

}  // namespace radiopt

#endif  // RADIOPT_BATCH_CLUSTER_SCRIPTS_H_
