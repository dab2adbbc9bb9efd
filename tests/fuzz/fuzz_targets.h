// The fuzz targets' bodies, shared by the libFuzzer binaries (tools/fuzz.sh)
// and by the ordinary tests, which replay the regression corpus under ASan:
// each reader gets bytes as a user's file and must accept them or refuse
// them with an InputError; anything else (a crash, a leak, another
// exception, a hang) is a bug.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace trc::fuzz {

enum class Outcome { Accepted, Refused };

// The bytes as a .glb (when they start with "glTF") or .gltf file, loaded.
Outcome gltf(const uint8_t* data, size_t size);
// The bytes as a settings file: parsed, made a job and an integrator.
Outcome settings(const uint8_t* data, size_t size);
// The bytes as a trc cache file (its checksum made to match), read and validated.
Outcome cache_file(const uint8_t* data, size_t size);

// The last refusal's message (tests print it).
const std::string& last_message();

}  // namespace trc::fuzz
