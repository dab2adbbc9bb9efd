#include "renderer/core/log.h"

#include <atomic>
#include <cstdio>
#include <mutex>
#include <set>

#include "renderer/core/error.h"

namespace trc::log {
namespace {
std::atomic<int> g_level{int(Level::Info)};
std::atomic<int> g_warnings{0};
std::mutex g_mutex;
std::set<std::string>& seen() {
  static std::set<std::string> s;
  return s;
}
void emit(Level l, const char* tag, const std::string& msg) {
  if (int(l) < g_level.load()) return;
  std::lock_guard<std::mutex> lock(g_mutex);
  std::fprintf(stderr, "trc: %s%s\n", tag, msg.c_str());
}
}  // namespace

void set_level(Level level) {
  g_level = int(level);
}
Level level() {
  return Level(g_level.load());
}
void debug(const std::string& msg) {
  emit(Level::Debug, "debug: ", msg);
}
void info(const std::string& msg) {
  emit(Level::Info, "", msg);
}
void warn(const std::string& msg) {
  ++g_warnings;
  emit(Level::Warn, "warning: ", msg);
}
void error(const std::string& msg) {
  emit(Level::Error, "error: ", msg);
}
bool warn_once(const std::string& key, const std::string& msg) {
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    if (!seen().insert(key).second) return false;
  }
  warn(msg);
  return true;
}
int warning_count() {
  return g_warnings.load();
}

}  // namespace trc::log

namespace trc {
void check_failed(const char* expr, const char* file, int line, const std::string& msg) {
  std::fprintf(stderr, "trc: internal error: %s:%d: CHECK(%s) failed: %s\n", file, line, expr,
               msg.c_str());
  std::abort();
}
}  // namespace trc
