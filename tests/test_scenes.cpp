// The shipped scenes: the generator reproduces them byte for byte, and each
// loads with the geometry its README claims.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "gltf_builder.h"
#include "renderer/scene/gltf_loader.h"

using namespace trc;
using namespace trc::test;

namespace {
std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
const std::string kSrc = TRC_SOURCE_DIR;
}  // namespace

TEST(Scenes, GeneratorIsDeterministicAndMatchesCommittedFiles) {
  std::string dir = temp_dir("gen");
  std::string cmd = "/usr/bin/python3 " + kSrc + "/tools/gen_scenes.py --out " + dir;
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  for (const char* name : {"cube_in_a_box", "furnace", "glossy_box"})
    for (const char* ext : {".gltf", ".bin", ".trc.json"}) {
      std::string rel = std::string(name) + "/" + name + ext;
      std::string made = slurp(dir + "/" + rel);
      ASSERT_FALSE(made.empty()) << rel;
      EXPECT_EQ(made, slurp(kSrc + "/scenes/" + rel)) << rel << " differs from the generator's output";
    }
}

TEST(Scenes, CubeInABoxHoldsWhatItClaims) {
  Scene s = load_gltf(kSrc + "/scenes/cube_in_a_box/cube_in_a_box.gltf");
  EXPECT_EQ(s.triangle_count(), 24u);  // the paper's 24 polygons
  EXPECT_EQ(s.emissive_triangle_count(), 2u);
  EXPECT_EQ(s.cameras.size(), 1u);
  EXPECT_FLOAT_EQ(s.anim_end, 16.f);  // 400 frames at 25 fps
  int animated = 0;
  for (size_t i = 0; i < s.instances.size(); ++i) animated += s.instance_animated(i);
  EXPECT_EQ(animated, 1);  // only the cube moves
}

TEST(Scenes, FurnaceIsClosed) {
  Scene s = load_gltf(kSrc + "/scenes/furnace/furnace.gltf");
  EXPECT_EQ(s.triangle_count(), 12u);
  EXPECT_EQ(s.emissive_triangle_count(), 12u);
}
