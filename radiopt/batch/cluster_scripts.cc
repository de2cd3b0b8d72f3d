#include "radiopt/batch/cluster_scripts.h"

#include <algorithm>

namespace radiopt {
namespace {

// Single-quoted for the shell (a quote inside becomes '\'').
std::string ShellQuote(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

// Double-quoted YAML scalar.
std::string YamlQuote(const std::string& text) {
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') quoted += '\\';
    quoted += c;
  }
  return quoted + "\"";
}

}  // namespace

std::string SlurmBatchScript(const ClusterJobOptions& o) {
  std::string array = "0-" + std::to_string(std::max(0, o.task_count - 1));
  if (o.max_parallel > 0) array += "%" + std::to_string(o.max_parallel);
  std::string s;
  s += "#!/bin/bash\n";
  s += "# Written by radiopt_batch slurm: one array task per batch task; a task\n";
  s += "# that finished earlier is skipped, so re-submitting resumes the batch.\n";
  s += "#   sbatch --wait " + o.batch_dir + "/radiopt_batch.sbatch\n";
  s += "#SBATCH --job-name=" + o.job_name + "\n";
  s += "#SBATCH --array=" + array + "\n";
  s += "#SBATCH --cpus-per-task=" + std::to_string(std::max(1, o.cpus_per_task)) + "\n";
  s += "#SBATCH --ntasks=1\n";
  s += "#SBATCH --output=" + o.batch_dir + "/logs/slurm-%A_%a.out\n";
  s += "#SBATCH --chdir=" + o.batch_dir + "\n";
  s += "exec " + ShellQuote(o.batch_program) + " run --out=" + ShellQuote(o.batch_dir) +
       (o.optimizer_path.empty() ? std::string() : " --optimizer=" + ShellQuote(o.optimizer_path)) +
       " --threads=\"${SLURM_CPUS_PER_TASK:-" + std::to_string(std::max(1, o.cpus_per_task)) +
       "}\"\n";
  return s;
}

std::string KubernetesIndexedJob(const ClusterJobOptions& o) {
  const int parallelism =
      o.max_parallel > 0 ? std::min(o.max_parallel, o.task_count) : o.task_count;
  const std::string cpus = std::to_string(std::max(1, o.cpus_per_task));
  std::string y;
  y += "# Written by radiopt_batch k8s: a Kubernetes Indexed Job, one pod per batch\n";
  y += "# task; each pod runs `radiopt_batch run`, which reads JOB_COMPLETION_INDEX.\n";
  y += "#   kubectl apply -f " + o.batch_dir + "/radiopt_batch.k8s.yaml\n";
  y += "apiVersion: batch/v1\n";
  y += "kind: Job\n";
  y += "metadata:\n";
  y += "  name: " + o.job_name + "\n";
  y += "spec:\n";
  y += "  completionMode: Indexed\n";
  y += "  completions: " + std::to_string(o.task_count) + "\n";
  y += "  parallelism: " + std::to_string(parallelism) + "\n";
  y += "  backoffLimitPerIndex: 1\n";
  y += "  template:\n";
  y += "    spec:\n";
  y += "      restartPolicy: Never\n";
  y += "      containers:\n";
  y += "      - name: radiopt\n";
  y += "        image: " + YamlQuote(o.image) + "\n";
  y += "        command: [" + YamlQuote(o.batch_program) + ", \"run\", " +
       YamlQuote("--out=" + o.batch_dir) + ", " + YamlQuote("--threads=" + cpus) +
       (o.optimizer_path.empty() ? std::string()
                                 : ", " + YamlQuote("--optimizer=" + o.optimizer_path)) +
       "]\n";
  // Kubernetes sets JOB_COMPLETION_INDEX itself from 1.22 on; naming it
  // here (from the pod's completion-index annotation, which the Job
  // controller leaves alone when the variable exists) makes the index
  // explicit and works on clusters that only annotate.
  y += "        env:\n";
  y += "        - name: JOB_COMPLETION_INDEX\n";
  y += "          valueFrom:\n";
  y += "            fieldRef: {fieldPath: \"metadata.annotations['batch.kubernetes.io/"
       "job-completion-index']\"}\n";
  y += "        resources:\n";
  y += "          requests: {cpu: " + YamlQuote(cpus) + "}\n";
  y += "          limits: {cpu: " + YamlQuote(cpus) + "}\n";
  y += "        volumeMounts:\n";
  y += "        - name: batch\n";
  y += "          mountPath: " + YamlQuote(o.batch_dir) + "\n";
  y += "      volumes:\n";
  y += "      - name: batch\n";
  if (o.volume_claim.empty()) {
    y += "        hostPath: {path: " + YamlQuote(o.batch_dir) + ", type: Directory}\n";
  } else {
    y += "        persistentVolumeClaim: {claimName: " + YamlQuote(o.volume_claim) + "}\n";
  }
  return y;
}

}  // namespace radiopt
