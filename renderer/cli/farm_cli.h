// `trc farm submit|status|check|cancel`: a shot rendered on a Slurm farm
// (renderer/farm/farm_job.h has the plan, renderer/farm/slurm.h the scheduler).
#pragma once

#include <string>
#include <vector>

namespace trc {

// a[0] == "farm". Exit codes as trc's: 0 ok, 1 failure (frames missing,
// sbatch refused), 2 bad input.
int cmd_farm(const std::vector<std::string>& a);

}  // namespace trc
