// Slurm through its own commands (sbatch, squeue, scontrol, scancel): the one
// place trc talks to the scheduler. The commands find the cluster as they
// always do (SLURM_CONF, /etc/slurm).
#pragma once

#include <string>
#include <vector>

namespace trc::farm::slurm {

// Whether sbatch can be run at all (on PATH).
bool available();

// `sbatch --parsable OPTIONS SCRIPT`: the job id. RenderError with sbatch's
// own message when it refuses.
std::string submit(const std::string& script, const std::vector<std::string>& options);

// A job, or one task of an array, that Slurm still queues or runs.
struct QueuedTask {
  std::string job;     // the (array) job id
  int task = -1;       // array task index; -1 for a plain job
  std::string state;   // PENDING, RUNNING, COMPLETING, ...
  std::string reason;  // why pending (Dependency, Resources, ...)
};
// The queued and running tasks of these jobs (squeue, one line per array task).
std::vector<QueuedTask> queue(const std::vector<std::string>& jobs);

// JobState and Reason of a job Slurm still remembers (scontrol), "" when it has forgotten it.
std::pair<std::string, std::string> job_state(const std::string& job);

void cancel(const std::vector<std::string>& jobs);

}  // namespace trc::farm::slurm
