// The fuzz targets' corpora replayed by the ordinary tests (so under ASan and
// UBSan in CI): every seed is accepted, and every regression input (issue
// 14's findings, and crashers the fuzzers found) is refused with an
// InputError instead of crashing, hanging or allocating without bound.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <vector>

#include "fuzz_targets.h"

namespace fs = std::filesystem;
using trc::fuzz::Outcome;

namespace {

using Target = Outcome (*)(const uint8_t*, size_t);

void replay(const std::string& kind, const std::string& target, Target run, Outcome want,
            size_t min_files) {
  fs::path dir = fs::path(TRC_SOURCE_DIR) / "tests" / "fuzz" / kind / target;
  size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::ifstream in(e.path(), std::ios::binary);
    std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
    Outcome got = run(bytes.data(), bytes.size());
    EXPECT_EQ(got, want) << e.path() << ": "
                         << (got == Outcome::Refused ? trc::fuzz::last_message() : "accepted");
    ++n;
  }
  EXPECT_GE(n, min_files) << dir;
}

}  // namespace

TEST(FuzzCorpus, SeedsAreAccepted) {
  replay("corpus", "gltf", trc::fuzz::gltf, Outcome::Accepted, 8);
  replay("corpus", "settings", trc::fuzz::settings, Outcome::Accepted, 4);
  replay("corpus", "cache_file", trc::fuzz::cache_file, Outcome::Accepted, 2);
}

TEST(FuzzCorpus, RegressionsAreRefused) {
  replay("regressions", "gltf", trc::fuzz::gltf, Outcome::Refused, 14);
  replay("regressions", "settings", trc::fuzz::settings, Outcome::Refused, 4);
  replay("regressions", "cache_file", trc::fuzz::cache_file, Outcome::Refused, 15);
}
