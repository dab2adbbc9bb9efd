// MP4 previews through ffmpeg, when the machine has it (Debian's ffmpeg):
// the one place trc runs it. Frames are a PNG sequence ('#' pattern).
#pragma once

#include <string>

namespace trc {

// Whether an ffmpeg executable is on PATH.
bool video_encoder_available();

// Encodes frames first .. first + count - 1 of `png_pattern` to an H.264 MP4
// at `path` (written to a temporary name, then renamed), each frame enlarged
// `scale` times without filtering and padded to even sizes (yuv420p needs
// them). False when ffmpeg is missing or fails.
bool encode_mp4(const std::string& png_pattern, int first, int count, double fps, int scale,
                const std::string& path);

}  // namespace trc
