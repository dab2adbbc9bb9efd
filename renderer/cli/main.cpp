#include <vector>

#include "renderer/cli/cli.h"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return trc::run_cli(args);
}
