#include "renderer/core/files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "renderer/core/error.h"

namespace trc {

namespace fs = std::filesystem;

const char* const kExrMagic = "\x76\x2f\x31\x01";
const char* const kPngMagic = "\x89PNG";
const char* const kCacheMagic = "TRCCACHE";

namespace {

std::string errno_text() {
  return std::strerror(errno);
}

struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

std::string size_text(uint64_t b) {
  if (b >= (uint64_t(1) << 30)) return std::to_string(b >> 30) + " GiB";
  if (b >= (uint64_t(1) << 20)) return std::to_string(b >> 20) + " MiB";
  return std::to_string(b) + " bytes";
}

}  // namespace

std::string read_input_file(const std::string& path, uint64_t max_bytes, const std::string& what) {
  Fd f;
  // O_NONBLOCK: opening a FIFO must not wait for a writer; it is refused below.
  f.fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (f.fd < 0) throw InputError(path, "", "cannot open " + what + ": " + errno_text());
  struct stat st;
  if (::fstat(f.fd, &st) != 0)
    throw InputError(path, "", "cannot stat " + what + ": " + errno_text());
  if (!S_ISREG(st.st_mode))
    throw InputError(path, "", "not a regular file (a folder, device or FIFO); expected " + what);
  uint64_t size = uint64_t(st.st_size);
  if (size > max_bytes)
    throw InputError(path, "",
                     what + " of " + size_text(size) + " is larger than the " +
                         size_text(max_bytes) + " trc reads");
  std::string bytes(size_t(size), '\0');
  size_t got = 0;
  while (got < bytes.size()) {
    ssize_t n = ::read(f.fd, bytes.data() + got, bytes.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw InputError(path, "", "cannot read " + what + ": " + errno_text());
    if (n == 0) break;  // shrank while reading
    got += size_t(n);
  }
  bytes.resize(got);
  return bytes;
}

std::string temporary_name(const std::string& path) {
  fs::path p(path);
  return (p.parent_path() / ("." + p.filename().string() + ".tmp" + std::to_string(getpid())))
      .string();
}

void publish_file(const std::string& tmp, const std::string& path) {
  std::error_code ec;
  fs::file_status st = fs::symlink_status(path, ec);
  if (fs::exists(st) && !fs::is_regular_file(st)) {
    fs::remove(tmp, ec);
    throw RenderError("will not replace " + path + ": it is not a regular file");
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    std::string why = ec.message();
    fs::remove(tmp, ec);
    throw RenderError("cannot rename " + tmp + " to " + path + ": " + why);
  }
}

void write_file_atomically(const std::string& path, const std::string& bytes) {
  publish_file(stage_file(path, bytes), path);
}

std::string stage_file(const std::string& path, const std::string& bytes) {
  fs::path dir = fs::path(path).parent_path();
  std::error_code ec;
  if (!dir.empty()) fs::create_directories(dir, ec);
  if (ec) throw RenderError("cannot create folder " + dir.string() + ": " + ec.message());
  std::string tmp = temporary_name(path);
  auto fail = [&](const std::string& what) {
    std::string why = errno_text();
    std::error_code e;
    fs::remove(tmp, e);
    throw RenderError("cannot write " + path + " (" + what + " " + tmp + ": " + why + ")");
  };
  {
    Fd f;
    f.fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (f.fd < 0) fail("creating");
    size_t done = 0;
    while (done < bytes.size()) {
      ssize_t n = ::write(f.fd, bytes.data() + done, bytes.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) fail("writing");
      done += size_t(n);
    }
    if (::fsync(f.fd) != 0) fail("syncing");
    int fd = f.fd;
    f.fd = -1;
    if (::close(fd) != 0) fail("closing");
  }
  return tmp;
}

void check_output_path(const std::string& path, const std::string& magic, const std::string& origin,
                       const std::string& pointer) {
  auto refuse = [&](const std::string& what) {
    throw InputError(origin, pointer, path + ": " + what);
  };
  fs::path p(path);
  fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir, ec)) refuse("cannot create its folder " + dir.string());
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    refuse("its folder " + dir.string() + " is not writable");
  fs::file_status st = fs::symlink_status(p, ec);
  if (!fs::exists(st)) return;
  if (!fs::is_regular_file(st))
    refuse("exists and is not a regular file (a folder, link or device); not replaced");
  Fd f;
  f.fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  std::string head(magic.size(), '\0');
  ssize_t n = f.fd >= 0 ? ::read(f.fd, head.data(), head.size()) : -1;
  if (n == 0) return;  // an empty file holds nothing to lose
  if (n != ssize_t(magic.size()) || head != magic)
    refuse("exists and is not a file trc wrote there (wrong signature); not replaced");
}

}  // namespace trc
