// The trc command line: `trc render`, `trc info`, `trc --help`.
// Exit codes: 0 ok, 1 render failure, 2 bad input.
#pragma once

#include <string>
#include <vector>

namespace trc {

int run_cli(const std::vector<std::string>& args);

}  // namespace trc
