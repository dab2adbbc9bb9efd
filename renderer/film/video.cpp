#include "renderer/film/video.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <vector>

#include "renderer/film/image_io.h"

extern char** environ;

namespace trc {
namespace fs = std::filesystem;

namespace {

// printf-style pattern for ffmpeg from a '#' pattern.
std::string printf_pattern(const std::string& p) {
  size_t a = p.find('#'), b = a;
  if (a == std::string::npos) return p;
  while (b < p.size() && p[b] == '#') ++b;
  return p.substr(0, a) + "%0" + std::to_string(b - a) + "d" + p.substr(b);
}

}  // namespace

bool video_encoder_available() {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  std::string d;
  while (std::getline(dirs, d, ':'))
    if (!d.empty() && ::access((d + "/ffmpeg").c_str(), X_OK) == 0) return true;
  return false;
}

bool encode_mp4(const std::string& png_pattern, int first, int count, double fps, int scale,
                const std::string& path) {
  if (!video_encoder_available()) return false;
  fs::create_directories(fs::path(path).parent_path());
  std::string tmp =
      fs::path(path).parent_path() / ("." + fs::path(path).filename().string() + ".tmp.mp4");
  std::vector<std::string> args = {"ffmpeg",
                                   "-y",
                                   "-loglevel",
                                   "error",
                                   "-framerate",
                                   std::to_string(fps),
                                   "-start_number",
                                   std::to_string(first),
                                   "-i",
                                   printf_pattern(png_pattern),
                                   "-frames:v",
                                   std::to_string(count),
                                   "-vf",
                                   "scale=iw*" + std::to_string(scale) + ":ih*" +
                                       std::to_string(scale) +
                                       ":flags=neighbor,pad=ceil(iw/2)*2:ceil(ih/2)*2",
                                   "-c:v",
                                   "libx264",
                                   "-pix_fmt",
                                   "yuv420p",
                                   "-f",
                                   "mp4",
                                   tmp};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  // No shell (no quoting), and stdin closed: ffmpeg would otherwise read the terminal.
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  pid_t pid = 0;
  int rc = posix_spawnp(&pid, "ffmpeg", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  int status = 0;
  if (rc != 0 || waitpid(pid, &status, 0) != pid || !WIFEXITED(status) ||
      WEXITSTATUS(status) != 0) {
    std::error_code ec;
    fs::remove(tmp, ec);
    return false;
  }
  publish_file(tmp, path);
  return true;
}

}  // namespace trc
