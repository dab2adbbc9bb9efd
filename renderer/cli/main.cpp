#include <vector>

#include "renderer/cli/cli.h"
#include "renderer/core/allocator.h"

int main(int argc, char** argv) {
  trc::keep_freed_memory();
  std::vector<std::string> args(argv + 1, argv + argc);
  return trc::run_cli(args);
}
