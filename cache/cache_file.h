// The temporal cache's record file: every record version of a record pass
// (its life [born, end), its values at birth and its temporal gradients), so
// that any frame of the range can be shaded from the file and the scene
// alone: on a farm, each frame by any process.
//
// Layout (little-endian): "TRCCACHE", u32 version, u64 header length, the
// header (JSON: scene, its content hash, settings, frame range, record
// count), u64 record count, the irradiance records (fixed 213-byte layout),
// u64 count, the radiance records (slot, life, p, n, t, R, u32 bands n, n^2
// coefficients, n^2 x 3 gradients, n^2 temporal gradients), and a 64-bit
// FNV-1a checksum of everything before it. Written to a temporary name, then
// renamed. Version 2 added the radiance records, version 3 the instance a
// record rides on (-1: none).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cache/radiance_record.h"
#include "cache/record.h"

namespace trc {

struct RecordVersion {
  uint32_t slot = 0;          // the record's id in the store (sums run in id order)
  int32_t born = 0, end = 0;  // used at frames born .. end - 1
  bool replaces = false;      // took over from the slot's previous version, at its location
  bool continues = false;     // the same life as the slot's previous version, with a smaller radius
  int32_t instance =
      -1;  // >= 0: it rides on this animated instance, and `record` is in its object space
  IrradianceRecord record;  // at birth (frame = born)
  Color gE{0};              // temporal gradients, per frame (paper eqs. 15-20)
  V3f g_r[3] = {V3f(0), V3f(0), V3f(0)};
  V3f g_p[3] = {V3f(0), V3f(0), V3f(0)};
  // The record extrapolated to frame f (paper eq. 14's E_K(t) and gradients).
  IrradianceRecord at(int f) const;
};

// A radiance record's life: its coefficients change linearly by g_lambda a
// frame (eq. 14 per coefficient); its translation gradients stay as at birth.
struct RadianceVersion {
  uint32_t slot = 0;
  int32_t born = 0, end = 0;
  bool replaces = false;
  RadianceRecord record;        // at birth
  std::vector<Color> g_lambda;  // per coefficient, per frame (empty: none)
  RadianceRecord at(int f) const;
};

constexpr uint32_t kCacheFileVersion = 3;
constexpr int64_t kMaxCacheFrame = 10000000;  // as /frames/start and /frames/end

void write_cache_file(const std::string& path, const nlohmann::json& header,
                      const std::vector<RecordVersion>& versions,
                      const std::vector<RadianceVersion>& radiance = {});

struct CacheFileData {
  nlohmann::json header;
  std::vector<RecordVersion> versions;
  std::vector<RadianceVersion> radiance;
};
// Throws InputError naming the file: unreadable, not a cache file, another
// version, truncated or corrupt (checksum), or any field the checksum cannot
// vouch for (a file made by someone else): the header's keys and types, counts
// against the header and the bytes left, lives inside the header's frames,
// slots below the count and never alive twice at once, finite values.
CacheFileData read_cache_file(const std::string& path);

// FNV-1a of bytes (names and keys).
uint64_t bytes_hash(const std::string& bytes);
// FNV-1a of a file's bytes (the scene's identity in the header); 0 when unreadable.
uint64_t file_hash(const std::string& path);

}  // namespace trc
