// Files a user names, read and written defensively. Inputs must be regular
// files (a device or FIFO would hang or never end) below a size the caller
// can afford; outputs are written whole to a temporary name, synced and
// renamed, so a full disk or a crash never publishes a partial file, and a
// path that holds something else (a device, a folder, another kind of file)
// is never replaced.
#pragma once

#include <cstdint>
#include <string>

namespace trc {

// Size bounds of the readers (bytes).
constexpr uint64_t kMaxJsonFileBytes = uint64_t(256) << 20;  // settings, farm.json, .gltf
constexpr uint64_t kMaxBinaryFileBytes = uint64_t(8) << 30;  // .glb, .bin buffers, cache files

// The bytes of a regular file of at most max_bytes; throws InputError naming
// the file ("what" says which kind of file it should be).
std::string read_input_file(const std::string& path, uint64_t max_bytes, const std::string& what);

// Writes `bytes` to a temporary name beside `path`, syncs, checks every write
// and renames it over `path`; on any failure removes the temporary file and
// throws RenderError, leaving what was at `path` untouched.
void write_file_atomically(const std::string& path, const std::string& bytes);

// The first half of write_file_atomically: the bytes written and synced under
// a temporary name beside `path`, which is returned (for publish_file). Lets a
// caller publish several files only once all of them are written.
std::string stage_file(const std::string& path, const std::string& bytes);

// Renames `tmp` over `path`; refuses (removing tmp) when `path` is something
// other than a regular file.
void publish_file(const std::string& tmp, const std::string& path);
std::string temporary_name(const std::string& path);

// Before any work: `path`'s folder can be made and written to, and whatever
// is at `path` may be replaced (absent, or a regular file starting with
// `magic`, the signature of the kind of file trc writes there). Throws
// InputError(origin, pointer, ...) naming the setting that gave the path.
void check_output_path(const std::string& path, const std::string& magic, const std::string& origin,
                       const std::string& pointer);

// File signatures of what trc writes.
extern const char* const kExrMagic;
extern const char* const kPngMagic;
extern const char* const kCacheMagic;

}  // namespace trc
