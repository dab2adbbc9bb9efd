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
  std::string dir = temp_dir("gen"), again = temp_dir("gen_again");
  for (const std::string& d : {dir, again}) {
    std::string cmd = "/usr/bin/python3 " + kSrc + "/tools/gen_scenes.py --out " + d;
    ASSERT_EQ(std::system(cmd.c_str()), 0);
  }
  // Every scene, twice: the same bytes.
  for (const char* name : {"cube_in_a_box", "furnace", "glossy_box", "moving_light", "flying_kite",
                           "japanese_interior", "spheres"})
    for (const char* ext : {".gltf", ".bin", ".trc.json"}) {
      std::string rel = std::string(name) + "/" + name + ext;
      std::string made = slurp(dir + "/" + rel);
      ASSERT_FALSE(made.empty()) << rel;
      EXPECT_EQ(made, slurp(again + "/" + rel)) << rel << " differs between two runs";
    }
  for (const char* png : {"flying_kite/kite.png", "flying_kite/planks.png"})
    EXPECT_EQ(slurp(dir + "/" + png), slurp(again + "/" + png)) << png;
  // The committed (small) scenes are the generator's output.
  for (const char* name : {"cube_in_a_box", "furnace", "glossy_box", "moving_light"})
    for (const char* ext : {".gltf", ".bin", ".trc.json"}) {
      std::string rel = std::string(name) + "/" + name + ext;
      EXPECT_EQ(slurp(dir + "/" + rel), slurp(kSrc + "/scenes/" + rel))
          << rel << " differs from the generator's output";
    }
}

namespace {
// The paper's larger scenes are generated, not committed: load the generator's output.
Scene generated(const std::string& name) {
  // A folder per scene: ctest runs these tests in parallel processes.
  std::string dir = temp_dir("gen_load_" + name);
  std::string cmd = "/usr/bin/python3 " + kSrc + "/tools/gen_scenes.py --out " + dir + " " + name;
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  return load_gltf(dir + "/" + name + "/" + name + ".gltf");
}
size_t animated_instances(const Scene& s) {
  size_t n = 0;
  for (size_t i = 0; i < s.instances.size(); ++i) n += s.instance_animated(i);
  return n;
}
size_t glossy_materials(const Scene& s) {
  size_t n = 0;
  for (const Material& m : s.materials) n += m.is_glossy();
  return n;
}
}  // namespace

TEST(Scenes, MovingLightHoldsWhatItClaims) {
  Scene s = generated("moving_light");
  EXPECT_EQ(s.triangle_count(), 24u);
  EXPECT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(animated_instances(s), 0u);  // only the light moves
  EXPECT_FLOAT_EQ(s.anim_end, 16.f);
}

TEST(Scenes, FlyingKiteHoldsWhatItClaims) {
  Scene s = generated("flying_kite");
  EXPECT_EQ(s.triangle_count(), 28246u);
  EXPECT_EQ(animated_instances(s), 2u);  // the kite and its tail (a child node)
  size_t textured = 0;
  for (const Material& m : s.materials) textured += m.base_color.valid();
  EXPECT_EQ(textured, 2u);
  EXPECT_FLOAT_EQ(s.anim_end, 12.f);
}

TEST(Scenes, JapaneseInteriorHoldsWhatItClaims) {
  Scene s = generated("japanese_interior");
  EXPECT_EQ(s.triangle_count(), 199738u);
  EXPECT_EQ(s.emissive_triangle_count(), 2210u);
  EXPECT_EQ(glossy_materials(s), 3u);    // polished wood, lacquer, glaze
  EXPECT_EQ(animated_instances(s), 5u);  // the lantern and four bowls
  EXPECT_FLOAT_EQ(s.anim_end, 30.f);
}

TEST(Scenes, SpheresHoldsWhatItClaims) {
  Scene s = generated("spheres");
  EXPECT_EQ(s.triangle_count(), 63372u);
  EXPECT_EQ(animated_instances(s), 66u);
  EXPECT_EQ(glossy_materials(s), 4u);  // the back wall and three sphere colours
  EXPECT_FLOAT_EQ(s.anim_end, 8.f);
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
