// `trc bench` and `trc report` (renderer/bench/ has the work).
#pragma once

#include <string>
#include <vector>

namespace trc {

int cmd_bench(const std::vector<std::string>& a);
int cmd_report(const std::vector<std::string>& a);

}  // namespace trc
