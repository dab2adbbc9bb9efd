// Inputs as an attacker would write them (issue 14's findings, one test
// each): every reader refuses what it cannot trust with a located message
// and exit 2, before allocating what it cannot afford, and nothing already on
// disk is lost when a write fails.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>

#include "cache/cache_file.h"
#include "gltf_builder.h"
#include "renderer/core/error.h"
#include "renderer/core/files.h"
#include "renderer/core/progress.h"
#include "renderer/scene/gltf_loader.h"
#include "test_job.h"

using namespace trc;
using namespace trc::test;
namespace fs = std::filesystem;

namespace {

const std::string kCube =
    std::string(TRC_SOURCE_DIR) + "/scenes/cube_in_a_box/cube_in_a_box.trc.json";

struct RunResult {
  int rc;
  std::string log;
};

// The trc binary under bash (for ulimit and traps); exit status and output.
RunResult run(const std::string& args, const std::string& prefix = "") {
  // One log per test process: ctest runs these tests in parallel.
  std::string log =
      fs::temp_directory_path() / ("trc_test_hardening_log_" + std::to_string(getpid()) + ".txt");
  std::string cmd =
      prefix + " timeout 120 " + std::string(TRC_BINARY) + " " + args + " > " + log + " 2>&1";
  int rc = std::system(("bash -c '" + cmd + "'").c_str());
  std::ifstream in(log);
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1,
          std::string(std::istreambuf_iterator<char>(in), {})};
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void put(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

#define EXPECT_REFUSED(r, text)                                                                 \
  do {                                                                                          \
    RunResult r_ = (r);                                                                         \
    EXPECT_EQ(r_.rc, 2) << r_.log;                                                              \
    EXPECT_NE(r_.log.find(text), std::string::npos) << "want '" << text << "' in:\n" << r_.log; \
  } while (0)

GltfBuilder small_scene() {
  GltfBuilder b;
  int m = b.lambert(0.5f);
  b.node({{"mesh", b.quad_y(1, 0, m)}});
  b.camera({0, 1, 3});
  b.light({{"type", "point"}, {"intensity", 100}}, {0, 2, 0});
  return b;
}

#define EXPECT_LOAD_ERROR(path, text)                                                  \
  do {                                                                                 \
    std::string m_ = load_error(path);                                                 \
    EXPECT_NE(m_.find(text), std::string::npos) << "want '" << text << "' in: " << m_; \
  } while (0)

std::string deep_arrays(int n) {
  return std::string(size_t(n), '[') + std::string(size_t(n), ']');
}

std::string glb(const Json& doc, const std::vector<uint8_t>& bin, uint32_t version = 2) {
  std::string json = doc.dump();
  while (json.size() % 4) json += ' ';
  std::string b(bin.begin(), bin.end());
  while (b.size() % 4) b += '\0';
  auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  uint32_t total = uint32_t(12 + 8 + json.size() + (b.empty() ? 0 : 8 + b.size()));
  std::string out =
      "glTF" + u32(version) + u32(total) + u32(uint32_t(json.size())) + u32(0x4E4F534A) + json;
  if (!b.empty()) out += u32(uint32_t(b.size())) + u32(0x004E4942) + b;
  return out;
}

// A valid cache file of cube_in_a_box, frames 0-3, made once per process
// (ctest -j runs the tests that use it side by side: a folder each).
const std::string& valid_cache() {
  static std::string path = [] {
    std::string d = temp_dir("hard_cache_" + std::to_string(getpid()));
    RunResult r = run(
        "records " + kCube +
        " --frames 0-3 --integrator trc --resolution 32x24 --spp 1 --set /ic/hemisphere_m=8 --set "
        "/ic/hemisphere_n=8 --set /trc/delta_max=4 --set /trc/cache_file=" +
        d + "/valid.trccache");
    EXPECT_EQ(r.rc, 0) << r.log;
    return d + "/valid.trccache";
  }();
  return path;
}

std::string cache_error(const std::string& path) {
  try {
    read_cache_file(path);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for " << path;
  return "";
}

// Rewrites the valid file through `edit` (records and header), with a correct checksum.
std::string edited_cache(const std::string& name, const std::function<void(CacheFileData&)>& edit) {
  CacheFileData d = read_cache_file(valid_cache());
  edit(d);
  std::string p = fs::path(valid_cache()).parent_path() / name;
  write_cache_file(p, d.header, d.versions, d.radiance);
  return p;
}

}  // namespace

// ---- Cache file: every field checked, not only the checksum ----

TEST(Hardening, CacheFileHeaderFieldsAreChecked) {
  ASSERT_NO_THROW(read_cache_file(valid_cache()));
  for (const char* key : {"a", "a_t", "delta_max", "frames", "records"}) {
    std::string p = edited_cache(std::string("no_") + key + ".trccache",
                                 [&](CacheFileData& d) { d.header.erase(key); });
    std::string m = cache_error(p);
    EXPECT_NE(m.find(std::string("header /") + key), std::string::npos) << m;
  }
  for (Json frames :
       {Json::array(), Json::array({0}), Json::array({"0", 3}), Json::array({3, 0})}) {
    std::string p =
        edited_cache("frames.trccache", [&](CacheFileData& d) { d.header["frames"] = frames; });
    EXPECT_NE(cache_error(p).find("header /frames"), std::string::npos) << frames.dump();
  }
}

TEST(Hardening, CacheFileLivesAndSlotsAreChecked) {
  ASSERT_GT(read_cache_file(valid_cache()).versions.size(), 2u);
  struct Case {
    const char* name;
    std::function<void(RecordVersion&)> edit;
    const char* want;
  };
  std::vector<Case> cases = {
      {"born_min", [](RecordVersion& v) { v.born = INT_MIN; }, "outside the header's frames"},
      {"end_max", [](RecordVersion& v) { v.end = INT_MAX; }, "outside the header's frames"},
      {"empty_life", [](RecordVersion& v) { v.end = v.born; }, "is empty"},
      {"slot_5000", [](RecordVersion& v) { v.slot = 5000; }, "not below the count"},
      {"slot_int_max", [](RecordVersion& v) { v.slot = 0x7FFFFFFF; }, "not below the count"},
      {"slot_uint_max", [](RecordVersion& v) { v.slot = 0xFFFFFFFF; }, "not below the count"},
      {"slot_1e8", [](RecordVersion& v) { v.slot = 100000000; }, "not below the count"},
      {"nan", [](RecordVersion& v) { v.record.E.y = std::nanf(""); }, "non-finite"},
      {"zero_radius", [](RecordVersion& v) { v.record.R = 0; }, "zero radius"},
      {"instance_minus_2", [](RecordVersion& v) { v.instance = -2; }, "instance below -1"},
  };
  for (const Case& c : cases) {
    std::string p = edited_cache(std::string(c.name) + ".trccache",
                                 [&](CacheFileData& d) { c.edit(d.versions[1]); });
    std::string m = cache_error(p);
    EXPECT_NE(m.find("record 1"), std::string::npos) << c.name << ": " << m;
    EXPECT_NE(m.find(c.want), std::string::npos) << c.name << ": " << m;
  }
  // Two versions of one slot alive at the same frame (the octree would abort: inserted twice).
  std::string p = edited_cache("twice.trccache", [](CacheFileData& d) {
    d.versions[1].slot = d.versions[0].slot;
    d.versions[1].born = d.versions[0].born;
    d.versions[1].end = d.versions[0].end;
  });
  EXPECT_NE(cache_error(p).find("alive twice"), std::string::npos);
}

TEST(Hardening, CacheFileCountsAreCheckedAgainstTheBytesBeforeAllocating) {
  std::string bytes = slurp(valid_cache());
  uint64_t hl;
  std::memcpy(&hl, bytes.data() + 12, 8);
  size_t count_at = 20 + size_t(hl);
  auto u64 = [](uint64_t v) { return std::string(reinterpret_cast<const char*>(&v), 8); };
  // The record count forged to n (and the header's too, when it agrees), checksum recomputed.
  auto forged = [&](uint64_t n, bool header_agrees) {
    CacheFileData d = read_cache_file(valid_cache());
    if (header_agrees) d.header["records"] = n;
    std::string h = d.header.dump();
    std::string rest = bytes.substr(count_at + 8, bytes.size() - 8 - (count_at + 8));
    std::string b = bytes.substr(0, 12) + u64(h.size()) + h + u64(n) + rest;
    b += u64(bytes_hash(b));
    std::string p = fs::path(valid_cache()).parent_path() / "count.trccache";
    put(p, b);
    return cache_error(p);
  };
  EXPECT_NE(forged(uint64_t(1) << 32, false).find("the header says"), std::string::npos);
  EXPECT_NE(forged(uint64_t(1) << 32, true).find("do not fit"), std::string::npos);
  EXPECT_NE(forged(~uint64_t(0) >> 1, true).find("do not fit"), std::string::npos);
}

TEST(Hardening, ForgedCacheFileExitsTwoThroughTheCli) {
  std::string p = edited_cache("cli.trccache", [](CacheFileData& d) { d.header.erase("a_t"); });
  std::string out = temp_dir("hard_cache_cli");
  EXPECT_REFUSED(run("render " + kCube +
                     " --frames 1-2 --integrator trc --resolution 32x24 --spp 1 --set "
                     "/ic/hemisphere_m=8 --set "
                     "/ic/hemisphere_n=8 --set /trc/delta_max=4 --no-preview --output " +
                     out + "/f.####.exr --cache " + p),
                 "header /a_t");
  EXPECT_TRUE(fs::is_empty(out));
}

// ---- Farm ----

TEST(Hardening, FarmFileFieldsAreChecked) {
  std::string d = temp_dir("hard_farm");
  RunResult r = run("farm submit " + kCube +
                    " --frames 0-3 --integrator path --resolution 16x12 --dry-run --dir " + d +
                    " --output " + d + "/f.####.exr");
  ASSERT_EQ(r.rc, 0) << r.log;
  Json good = Json::parse(slurp(d + "/farm.json"));
  auto status_of = [&](const Json& j) {
    put(d + "/farm.json", j.dump(1));
    return run("farm status " + d);
  };
  // A submission without tasks was a heap-use-after-free.
  Json j = good;
  j["submissions"] = Json::array({{{"time", "t"}, {"shade", {{"job", "7"}}}}});
  EXPECT_REFUSED(status_of(j), "/submissions/0/shade/tasks");
  j["submissions"] = Json::array({7});
  EXPECT_REFUSED(status_of(j), "/submissions/0");
  for (Json frames : {Json::array({0, 2147483647}), Json::array({7, 0}), Json::array({-1, 3})}) {
    j = good;
    j["job"]["frames"] = frames;
    SCOPED_TRACE(frames.dump());
    EXPECT_REFUSED(status_of(j), "/job");
  }
  for (Json chunk : {Json(0), Json(-1), Json(uint64_t(-1)), Json(1e9)}) {
    j = good;
    j["job"]["chunk"] = chunk;
    SCOPED_TRACE(chunk.dump());
    EXPECT_REFUSED(status_of(j), "/job");
  }
  j = good;
  j["job"]["cpus"] = -2;
  EXPECT_REFUSED(status_of(j), "/job");
  put(d + "/farm.json", good.dump());
  EXPECT_EQ(run("farm status " + d).rc, 0);
  // And on the command line.
  EXPECT_REFUSED(run("farm submit " + kCube + " --frames 0-2147483647 --dry-run --dir " + d),
                 "/frames/end");
  EXPECT_REFUSED(run("farm submit " + kCube + " --frames 0-3 --chunk 0 --dry-run --dir " + d),
                 "--chunk");
  EXPECT_REFUSED(run("farm submit " + kCube + " --frames 0-3 --cpus -1 --dry-run --dir " + d),
                 "--cpus");
}

// ---- Outputs: never replace what is not ours, never publish a partial file ----

TEST(Hardening, OutputsReplaceOnlyTheirOwnKindOfFile) {
  std::string d = temp_dir("hard_out");
  std::string scene = small_scene().write(d);
  std::string fifo = d + "/fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0644), 0);
  fs::create_directories(d + "/folder");
  std::string base = "render " + scene +
                     " --frames 0-1 --integrator trc --resolution 16x12 --spp 1 --set "
                     "/ic/hemisphere_m=6 --set /ic/hemisphere_n=6 --no-preview --output " +
                     d + "/f.####.exr";
  std::string gltf_before = slurp(scene);
  EXPECT_REFUSED(run(base + " --set /trc/cache_file=" + scene), "/trc/cache_file");
  EXPECT_EQ(slurp(scene), gltf_before);
  EXPECT_REFUSED(run(base + " --set /trc/cache_file=" + fifo), "not a regular file");
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_REFUSED(run(base + " --set /trc/cache_file=" + d + "/folder"), "not a regular file");
  EXPECT_FALSE(fs::exists(d + "/f.0000.exr"));  // refused before any frame
  // A frame path that holds a glTF: refused before rendering.
  fs::copy_file(scene, d + "/g.0000.exr");
  EXPECT_REFUSED(run("render " + scene + " --resolution 16x12 --spp 1 --no-preview --output " + d +
                     "/g.####.exr"),
                 "/output/path");
  EXPECT_EQ(slurp(d + "/g.0000.exr"), gltf_before);
  // An output folder that cannot be made (a file is in its way): exit 2 before the record pass.
  EXPECT_REFUSED(run("render " + scene +
                     " --integrator trc --resolution 16x12 --spp 1 --no-preview --output " + scene +
                     "/sub/f.####.exr"),
                 "cannot create its folder");
}

TEST(Hardening, AFullDiskKeepsTheFramesAlreadyThere) {
  std::string d = temp_dir("hard_full");
  std::string scene = small_scene().write(d);
  std::string args =
      "render " + scene + " --resolution 64x48 --spp 1 --output " + d + "/f.####.exr";
  ASSERT_EQ(run(args).rc, 0);
  std::string exr = slurp(d + "/f.0000.exr"), png = slurp(d + "/f.0000.png");
  ASSERT_GT(exr.size(), 2048u);
  ASSERT_GT(png.size(), 0u);
  // ulimit -f: writes past 2 KiB fail (EFBIG), as on a full disk.
  RunResult r = run(args, "trap \"\" XFSZ; ulimit -f 2;");
  EXPECT_NE(r.rc, 0) << r.log;
  EXPECT_EQ(slurp(d + "/f.0000.exr"), exr);
  EXPECT_EQ(slurp(d + "/f.0000.png"), png);
  // A new frame: nothing published, no temporary left.
  r = run("render " + scene + " --resolution 64x48 --spp 1 --output " + d + "/new.####.exr",
          "trap \"\" XFSZ; ulimit -f 2;");
  EXPECT_NE(r.rc, 0);
  for (const auto& e : fs::directory_iterator(d)) {
    std::string name = e.path().filename();
    EXPECT_EQ(name.find("new."), std::string::npos) << name;
    EXPECT_EQ(name.find(".tmp"), std::string::npos) << name;
  }
}

TEST(Hardening, WriteFileAtomicallyLeavesNoTemporaryOnFailure) {
  std::string d = temp_dir("hard_atomic");
  fs::create_directories(d + "/taken");
  EXPECT_THROW(write_file_atomically(d + "/taken", "x"),
               RenderError);  // a folder is never replaced
  EXPECT_TRUE(fs::is_directory(d + "/taken"));
  size_t n = 0;
  for (const auto& e : fs::directory_iterator(d)) n += e.path().filename() != "taken";
  EXPECT_EQ(n, 0u);
}

// ---- Settings files ----

TEST(Hardening, DeepNestingAndDevicesAreRefused) {
  std::string d = temp_dir("hard_settings");
  std::string scene = small_scene().write(d);
  put(d + "/deep.json", "{\"scene\": \"scene.gltf\", \"x\": " + std::string(100000, '[') +
                            std::string(100000, ']') + "}");
  EXPECT_REFUSED(run("render " + d + "/deep.json"), "nested deeper than");
  std::string objs;
  for (int i = 0; i < 100000; ++i) objs += "{\"a\":";
  objs += "1" + std::string(100000, '}');
  put(d + "/deep_obj.json", "{\"scene\": \"scene.gltf\", \"x\": " + objs + "}");
  EXPECT_REFUSED(run("render " + d + "/deep_obj.json"), "nested deeper than");
  put(d + "/zero.json", "{\"scene\": \"/dev/zero\"}");
  EXPECT_REFUSED(run("render " + d + "/zero.json"), "not a regular file");
  EXPECT_REFUSED(run("render /dev/zero"), "not a regular file");
  // Unsigned integers beyond int do not wrap to a valid value.
  EXPECT_REFUSED(run("render " + scene + " --set /camera=4294967296 --resolution 8x8"), "/camera");
  EXPECT_REFUSED(run("render " + scene + " --set /spp=4294967297 --resolution 8x8"), "/spp");
}

TEST(Hardening, MemoryIsEstimatedAndRefusedBeforeAllocating) {
  std::string d = temp_dir("hard_mem");
  std::string scene = small_scene().write(d);
  // An explicit limit: the default (80% of this machine's memory) differs between machines.
  EXPECT_REFUSED(
      run("render " + scene + " --resolution 16384x16384 --set /limits/memory_gb=16 --output " + d +
          "/f.####.exr"),
      "/limits/memory_gb");
  EXPECT_REFUSED(
      run("render " + scene +
          " --integrator ic --resolution 640x480 --spp 64 --set /limits/memory_gb=0.01 --output " +
          d + "/f.####.exr"),
      "needs about");
  EXPECT_EQ(
      run("render " + scene + " --resolution 16x12 --spp 1 --set /limits/memory_gb=0.01 --output " +
          d + "/f.####.exr")
          .rc,
      0);
  // trc's kept gather hits, which grow with the records as they are placed:
  // within the estimate up front, refused at the frame that would pass the
  // limit. The limit is the estimate (which grows with the machine's
  // threads) plus 4 MiB, a dozen records' hits.
  Seq seq(kCube, {{"/integrator", "trc"}, {"/resolution", Json::array({96, 72})}});
  double limit_gb = double(seq.session->memory_estimate(*seq.integrator) + (4u << 20)) /
                    double(uint64_t(1) << 30);
  RunResult r = run("render " + kCube + " --integrator trc --frames 0-1 --resolution 96x72" +
                    " --set /limits/memory_gb=" + std::to_string(limit_gb) + " --output " + d +
                    "/t.####.exr");
  EXPECT_REFUSED(r, "frame 0: trc keeps each record's gather hits");
  EXPECT_NE(r.log.find("memory estimate"), std::string::npos) << r.log;
  EXPECT_FALSE(fs::exists(d + "/t.0000.exr"));
}

// ---- glTF ----

TEST(Hardening, GltfOffsetsNearTwoToTheSixtyFourDoNotWrap) {
  std::string d = temp_dir("hard_offsets");
  GltfBuilder b = small_scene();
  b.doc["accessors"][0]["byteOffset"] = uint64_t(-8);
  EXPECT_LOAD_ERROR(b.write(d), "/accessors/0/byteOffset");
  b = small_scene();
  b.doc["bufferViews"][0]["byteOffset"] = (uint64_t(1) << 53) - 4;
  EXPECT_LOAD_ERROR(b.write(d), "/bufferViews/0");
  b = small_scene();
  b.doc["accessors"][0]["byteOffset"] = (uint64_t(1) << 53) - 4;
  EXPECT_LOAD_ERROR(b.write(d), "do not fit");
  // A view not at offset 0 whose accessor asks for more than the view: not the neighbour's data.
  b = small_scene();
  b.doc["accessors"][1]["count"] = 12;
  EXPECT_LOAD_ERROR(b.write(d), "do not fit in buffer view 1");
}

TEST(Hardening, GltfCountsAreCheckedBeforeAllocating) {
  std::string d = temp_dir("hard_counts");
  GltfBuilder b = small_scene();
  b.doc["accessors"][0]["count"] = 2147483647;
  EXPECT_LOAD_ERROR(b.write(d), "do not fit");
  b = small_scene();
  b.doc["accessors"][0].erase("bufferView");
  b.doc["accessors"][0]["count"] = 2147483647;
  EXPECT_LOAD_ERROR(b.write(d), "without a buffer view");
}

TEST(Hardening, GltfWrongJsonTypesAreRefusedWithTheirPointer) {
  std::string d = temp_dir("hard_types");
  struct Case {
    std::function<void(Json&)> edit;
    const char* where;
  };
  std::vector<Case> cases = {
      {[](Json& j) {
         j["nodes"][0]["translation"] = {"a", 0, 0};
       },
       "/nodes/0/translation"},
      {[](Json& j) { j["materials"][0]["doubleSided"] = "yes"; }, "/materials/0/doubleSided"},
      {[](Json& j) { j["nodes"][2]["extensions"]["KHR_lights_punctual"]["light"] = 0.5; },
       "/nodes/2/extensions/KHR_lights_punctual/light"},
      {[](Json& j) { j["bufferViews"][0]["byteStride"] = -4; }, "/bufferViews/0/byteStride"},
      {[](Json& j) { j["bufferViews"][0]["byteStride"] = 2; }, "/bufferViews/0/byteStride"},
      {[](Json& j) { j["asset"]["version"] = "3.0"; }, "/asset/version"},
      {[](Json& j) { j["accessors"][0]["componentType"] = 5121; }, "POSITION must be float"},
      {[](Json& j) {
         j["buffers"] = Json::array({{{"uri", "%zz.bin"}, {"byteLength", 4}}});
       },
       "percent-escape"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    GltfBuilder b = small_scene();
    std::string p = b.write(d);
    Json j = Json::parse(slurp(p));
    cases[i].edit(j);
    put(p, j.dump());
    EXPECT_LOAD_ERROR(p, cases[i].where);
  }
  // 20,000 nested arrays in extras (built as text: a JSON library's dump would recurse).
  std::string p = small_scene().write(d);
  std::string text = slurp(p);
  put(p, "{\"extras\": " + deep_arrays(20000) + "," + text.substr(1));
  EXPECT_LOAD_ERROR(p, "nested deeper than");
  // Through the CLI: exit 2, not 1 from a stoi exception.
  GltfBuilder b = small_scene();
  p = b.write(d);
  Json j = Json::parse(slurp(p));
  j["buffers"][0]["uri"] = "%zz.bin";
  put(p, j.dump());
  EXPECT_REFUSED(run("render " + p + " --resolution 8x8"), "percent-escape");
}

TEST(Hardening, GlbContainerIsChecked) {
  std::string d = temp_dir("hard_glb");
  GltfBuilder b = small_scene();
  Json doc = b.doc;
  doc["buffers"] = Json::array({{{"byteLength", b.bin.size()}}});
  put(d + "/ok.glb", glb(doc, b.bin));
  EXPECT_NO_THROW(load_gltf(d + "/ok.glb"));
  put(d + "/v1.glb", glb(doc, b.bin, 1));
  EXPECT_LOAD_ERROR(d + "/v1.glb", "version 1");
  std::string cut = glb(doc, b.bin);
  put(d + "/cut.glb", cut.substr(0, cut.size() - 16));
  EXPECT_LOAD_ERROR(d + "/cut.glb", "GLB header");
  // A buffer uri "." (a folder): refused, not read as 2^63 bytes.
  Json dot = doc;
  dot["buffers"] = Json::array({{{"byteLength", b.bin.size()}, {"uri", "."}}});
  put(d + "/dot.glb", glb(dot, {}));
  EXPECT_LOAD_ERROR(d + "/dot.glb", "/buffers/0/uri");
  std::string deep = glb(doc, b.bin);
  std::string nested = deep_arrays(20000);  // as the JSON chunk's first member, lengths fixed up
  std::string json = "{\"extras\": " + nested + "," + doc.dump().substr(1);
  while (json.size() % 4) json += ' ';
  auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  std::string bin(b.bin.begin(), b.bin.end());
  while (bin.size() % 4) bin += '\0';
  deep = "glTF" + u32(2) + u32(uint32_t(28 + json.size() + bin.size())) +
         u32(uint32_t(json.size())) + u32(0x4E4F534A) + json + u32(uint32_t(bin.size())) +
         u32(0x004E4942) + bin;
  put(d + "/deep.glb", deep);
  EXPECT_LOAD_ERROR(d + "/deep.glb", "nested deeper than");
}

TEST(Hardening, HugeNumbersAreRefusedNamingTheirField) {
  std::string d = temp_dir("hard_huge");
  auto refused = [&](const std::function<void(GltfBuilder&)>& edit, const std::string& want) {
    GltfBuilder b = small_scene();
    edit(b);
    std::string p = b.write(d);
    EXPECT_REFUSED(run("render " + p + " --resolution 8x8 --spp 1 --output " + d + "/f.####.exr"),
                   want);
  };
  // The camera is node 1, the light node 2.
  refused([](GltfBuilder& b) { b.doc["nodes"][1]["translation"] = {1e300, 0, 0}; }, "/nodes/1");
  refused(
      [](GltfBuilder& b) {  // two nested 3e38 translations: each finite, their sum not
        b.doc["nodes"][0]["translation"] = {3e38, 0, 0};
        b.doc["nodes"][0]["children"] = {3};
        b.node({{"translation", {3e38, 0, 0}}, {"mesh", 0}}, false);
        b.doc["nodes"][0].erase("mesh");
      },
      "/nodes/3");
  refused(
      [](GltfBuilder& b) {
        int e = b.lambert(0.5f, 10.f);
        b.node({{"mesh", b.quad_y(0.1f, 1.5f, e, true)}, {"scale", {1e300, 1, 1}}});
      },
      "/nodes/3");
  refused(
      [](GltfBuilder& b) {
        int e = b.lambert(0.5f, 10.f);
        b.doc["materials"][e]["extensions"]["KHR_materials_emissive_strength"]["emissiveStrength"] =
            1e300;
      },
      "emissiveStrength");
  refused(
      [](GltfBuilder& b) {
        b.doc["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"] = 1e300;
      },
      "/intensity");
  refused(
      [](GltfBuilder& b) {
        b.doc["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] = {1e300, 1, 1, 1};
      },
      "baseColorFactor");
  refused(
      [](GltfBuilder& b) {
        b.doc["materials"][0]["extras"]["trc"]["kd"] = {1e300, 0, 0};
      },
      "/extras/trc/kd");
}

// ---- A render that takes days says so ----

TEST(Hardening, DurationsPastADayReadInDays) {
  EXPECT_EQ(format_duration(42), "42s");
  EXPECT_EQ(format_duration(3 * 3600 + 20 * 60), "3h20m");
  EXPECT_EQ(format_duration(3 * 86400 + 4 * 3600 + 59), "3d04h");
  EXPECT_EQ(format_duration(1e300), ">1e6 days");
}

// A frame with a non-finite pixel writes neither its EXR nor its preview.
TEST(Hardening, NoPreviewOfAFrameWhoseExrIsRefused) {
  std::string d = temp_dir("hard_nan_preview");
  std::string scene = small_scene().write(d);
  std::ofstream(d + "/job.json") << Json{
      {"scene", "scene.gltf"},
      {"resolution", {8, 6}},
      {"output",
       {{"path", d + "/f.####.exr"}}}}.dump();
  TestJob j(d + "/job.json", {});
  auto integrator = create_integrator(j.settings);
  Session session(j.scene, j.job, j.settings);
  FrameContext ctx = session.frame(0);
  Film film(8, 6);
  film.beauty[3] = Color(std::nanf(""));
  EXPECT_THROW(session.write(ctx, film, FrameStats(), 0.1, *integrator), RenderError);
  EXPECT_FALSE(fs::exists(d + "/f.0000.png"));
  EXPECT_FALSE(fs::exists(d + "/f.0000.exr"));
}
