// Errors a user can act on. An InputError names the file and the place in it
// (a JSON pointer such as /nodes/3/rotation) and maps to exit code 2; a
// RenderError is a failure while rendering (exit code 1).
#pragma once

#include <stdexcept>
#include <string>

namespace trc {

class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, const std::string& where, const std::string& what)
      : std::runtime_error(format(file, where, what)), file_(file), where_(where) {}
  const std::string& file() const { return file_; }
  const std::string& where() const { return where_; }

 private:
  static std::string format(const std::string& file, const std::string& where,
                            const std::string& what) {
    std::string s = file;
    if (!where.empty()) s += (s.empty() ? "" : ": ") + where;
    return s + (s.empty() ? "" : ": ") + what;
  }
  std::string file_, where_;
};

class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Invariant check that prints the failing expression; for programmer errors, not user input.
[[noreturn]] void check_failed(const char* expr, const char* file, int line,
                               const std::string& msg);
#define TRC_CHECK(cond, msg)                                          \
  do {                                                                \
    if (!(cond)) ::trc::check_failed(#cond, __FILE__, __LINE__, msg); \
  } while (0)

}  // namespace trc
